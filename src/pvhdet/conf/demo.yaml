# `pvhdet demo [profile=quick]`: baseline vs PVH on the synthetic Wildtrack rig, on the CPU: detection
# and tracking metrics, figures.
defaults:
  - _self_
  - paths: default
  - hydra: default
  - profile: default
  - tracker: kalman
task_name: demo
seed: 0
parallel: true    # train the models side by side, one thread each (false: one after the other)
models:
  baseline:
    label: "Baseline (3D feature pulling)"
    overrides: [occupancy=none, fusion=none]
  pvh:
    label: "+PVH (Mult & Concat, ours)"
    overrides: [occupancy=pvh, fusion=mult_concat]
