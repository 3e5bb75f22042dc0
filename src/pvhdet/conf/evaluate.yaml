# `pvhdet evaluate pred=<test.txt> gt=<gt.txt> [mvdet_compat=true] [json=<out.json>]`
defaults:
  - _self_
  - hydra: default
task_name: evaluate
pred: ???
gt: ???
cell: 0.025           # metres per grid unit of the files (2.5 cm for Wildtrack/MultiviewX)
threshold_m: 0.5
mvdet_compat: false   # only frames with predictions count, MODA clipped at 0 (the reference tool)
json: null
hydra:
  output_subdir: null
