# `pvhdet collect <sweep dir> [references=[fusion=none]] [out=<dir>]`: a sweep's jobs as tables with seed statistics
defaults:
  - _self_
  - hydra: default
task_name: collect
dir: ???              # the multirun folder (hydra.sweep.dir), or the bare first argument
references: null      # rows the Δ MODA columns compare to, [key=value[,key=value]]; default [fusion=none, "fusion=mult_concat,occupancy=pvh"]
resamples: 2000       # bootstrap draws of the paired MODA difference
out: null             # where results.md/json/png go; default: dir
hydra:
  output_subdir: null
