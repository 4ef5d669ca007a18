# malformed: YAML syntax: a closing brace with no opening one
name: yaml_stray_flow_end
robot:
  primitives:
    - {type: sphere, radius: 0.5}
}
