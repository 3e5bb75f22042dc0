# `pvhdet demo [profile=quick]`: baseline vs PVH on the synthetic Wildtrack rig, on the CPU.
defaults:
  - _self_
  - paths: default
  - hydra: default
  - profile: default
task_name: demo
seed: 0
models:
  baseline:
    label: "Baseline (3D feature pulling)"
    overrides: [occupancy=none, fusion=none]
  pvh:
    label: "+PVH (Mult & Concat, ours)"
    overrides: [occupancy=pvh, fusion=mult_concat]
