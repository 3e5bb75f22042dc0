# The default demo: the whole 400-frame synthetic Wildtrack rig, the demo's CPU configuration (experiment/cpu_demo.yaml).
name: default
experiment: cpu_demo
overrides: []
