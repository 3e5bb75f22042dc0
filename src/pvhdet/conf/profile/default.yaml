# The default demo: the whole 400-frame synthetic Wildtrack rig, the CPU configuration.
name: default
experiment: cpu_synthetic
overrides: []
