# `pvhdet bench [scales=[cpu]] [nz=[4]] [repeats=5]`: prints a table, writes JSON.
defaults:
  - _self_
  - hydra: default
task_name: bench
scales: [cpu, paper]
nz: [4, 8]
repeats: 5
threads: 2
cases: [lift_naive, lift_ours, lift_ours_cached, occupancy_vh, occupancy_pvh, forward_baseline, forward_pvh, forward_pvh_bf16, train_baseline, train_pvh, train_pvh_bf16, render]  # also: forward_pvh_compiled (compiles ~1 min)
out: null
hydra:
  output_subdir: null
