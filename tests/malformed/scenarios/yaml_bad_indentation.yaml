# malformed: YAML syntax: a key indented under a scalar value
name: yaml_bad_indentation
  dt: 0.01
