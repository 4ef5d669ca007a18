# malformed: YAML: an alias to an anchor that is not defined
name: yaml_undefined_alias
robot:
  primitives:
    - {type: sphere, radius: 0.5}
description: *nothing
