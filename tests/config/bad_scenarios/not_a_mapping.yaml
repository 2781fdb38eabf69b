# expect-key: 
# expect-message: must be a mapping
- just
- a list

