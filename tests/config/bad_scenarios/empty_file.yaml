# expect-key: 
# expect-message: empty
# nothing here

