# `pvhdet data-check data=<wildtrack|multiviewx|generic> data.root=<dir> [source=<silhouette source>]`
defaults:
  - _self_
  - paths: default
  - grid: default
  - data: wildtrack
  - hydra: default
task_name: data-check
source: null             # a silhouette source to score (not `masks`: that is the config group of +masks=): IoU against mask_reference, share of annotated boxes covered
mask_reference: rendered # the reference masks of the IoU (skipped where the dataset has none; null: no IoU)
min_cover: 0.3           # a person counts as covered when the masks mark this share of its box
hydra:
  output_subdir: null
