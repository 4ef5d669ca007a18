# malformed: the top level is a plain scalar
just a string
