# malformed: a mapping key that is a list
name: yaml_non_scalar_key
? [a, b]
: 1
robot:
  primitives:
    - {type: sphere, radius: 0.5}
