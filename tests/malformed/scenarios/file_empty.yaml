# malformed: an empty file
