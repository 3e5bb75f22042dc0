# @package _global_
# The paper's hull table (its Table 3, +VH vs +PVH, both fused by multiply-and-concatenate) and
# one row beyond it (pvh_min2: the PVH where at least 2 valid views see a voxel), as a sweep that
# combines with any experiment and with seeds:
#   pvhdet fit -m +sweep=hull experiment=ablation_multiviewx seed=0,1,2
# The fusion and hull sweeps can share one folder (hydra.sweep.dir=<dir>; their common row, Mult
# & Concat PVH, runs once; see base.yaml). Then: pvhdet collect <dir>.
defaults:
  - base
hydra:
  sweeper:
    params:
      fusion: mult_concat
      occupancy: visual_hull,pvh,pvh_min2
