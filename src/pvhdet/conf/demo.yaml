# `pvhdet demo [profile=quick]`: baseline vs PVH on the synthetic Wildtrack rig, on the CPU: detection
# and tracking metrics, figures.
defaults:
  - _self_
  - paths: default
  - hydra: default
  - profile: default
  - tracker: offline
task_name: demo
seed: 0
# Printed under the table: what one seed's numbers support (measured: README, Evidence).
seed_note: >-
  A seed moves a row by about 1 MODA here (this demo gave 96.8 / 96.8 and, with seed=1, 95.8 / 96.6),
  so rows closer than that are within noise; differences beyond noise need the seeded sweeps
  (pvhdet fit -m +sweep=fusion|hull ... seed=0,1,2; pvhdet collect).
parallel: true    # train the models side by side, the cores shared out evenly (false: one after the other)
models:
  baseline:
    label: "Baseline (3D feature pulling)"
    overrides: [occupancy=none, fusion=none]
  pvh:
    label: "+PVH (Mult & Concat, ours)"
    overrides: [occupancy=pvh, fusion=mult_concat]
