# malformed: a file with nothing but a comment
# nothing here
