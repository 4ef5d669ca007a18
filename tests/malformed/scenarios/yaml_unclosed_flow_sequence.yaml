# malformed: YAML syntax: a flow sequence that is never closed
name: yaml_unclosed_flow_sequence
robot: {primitives: [{type: sphere, radius: 0.5}
