# `pvhdet evaluate pred=<test.txt> gt=<gt.txt> [frames=<frames.txt>] [compat=mvdetr|mvdet] [json=<out.json>]`
defaults:
  - _self_
  - hydra: default
task_name: evaluate
pred: ???
gt: ???
frames: null          # the evaluated frame list written beside gt.txt: an empty frame is scored as empty
cell: 0.025           # metres per grid unit of the files (2.5 cm for Wildtrack/MultiviewX)
threshold_m: 0.5
compat: null          # mvdetr | mvdet: that reference evaluator's frames and rules, MODA clipped at 0
json: null
hydra:
  output_subdir: null
