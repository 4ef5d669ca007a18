# malformed: the top level is a list, not a mapping
- name: a
- name: b
