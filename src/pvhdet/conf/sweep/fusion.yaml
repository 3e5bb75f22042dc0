# @package _global_
# The paper's fusion table (its Table 2): the baseline and the four ways to fuse the PVH with the
# feature volume, as a sweep that combines with any experiment and with seeds:
#   pvhdet fit -m +sweep=fusion experiment=ablation_multiviewx seed=0,1,2
# The fusion and hull sweeps can share one folder (hydra.sweep.dir=<dir>; their common row, Mult
# & Concat PVH, runs once; see base.yaml). Then: pvhdet collect <dir>.
# Narrowed to the two main rows (`fusion=none,mult_concat`) it is also the default condition of
# the evidence sweeps (density.yaml, cameras.yaml, masks.yaml).
defaults:
  - base
hydra:
  sweeper:
    params:
      occupancy: pvh
      fusion: none,concat,mult,mult_add,mult_concat
