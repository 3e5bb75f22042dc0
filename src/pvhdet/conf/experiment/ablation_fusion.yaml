# @package _global_
# The paper's Table 2, the five ways to fuse the PVH with the feature volume, as one multirun on
# the CPU configuration (fusion=none is the baseline; its occupancy is not computed):
#   pvhdet fit -m experiment=ablation_fusion
# On a real dataset with the paper's settings (GPU):
#   pvhdet fit -m experiment=paper_wildtrack fusion=none,concat,mult,mult_add,mult_concat data.root=...
defaults:
  - cpu_synthetic
  - override /occupancy: pvh

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      fusion: none,concat,mult,mult_add,mult_concat
