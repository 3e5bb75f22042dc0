# @package _global_
# The paper's Table 3, visual hull (VH) against probabilistic visual hull (PVH), both fused by
# multiply-and-concatenate, as one multirun on the CPU configuration:
#   pvhdet fit -m experiment=ablation_hull
# On a real dataset (GPU):
#   pvhdet fit -m experiment=paper_wildtrack occupancy=visual_hull,pvh data.root=...
defaults:
  - cpu_synthetic
  - override /fusion: mult_concat

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      occupancy: visual_hull,pvh
