# malformed: YAML syntax: a key at an indentation that matches no mapping
name: yaml_dedented_key
robot:
  primitives:
  - {type: sphere, radius: 0.5}
 dt: 0.01
