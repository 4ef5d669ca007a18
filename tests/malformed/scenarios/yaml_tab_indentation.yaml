# malformed: YAML syntax: a tab used for indentation
name: yaml_tab_indentation
	robot: {}
