# Record nothing.
enabled: false
