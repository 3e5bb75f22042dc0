# @package _global_
# The ablation benchmark (ablation_multiviewx: the CPU configuration on the synthetic MultiviewX
# rig, 360 training frames, last checkpoint tested) tested on scenes it was not trained on
# (data=synthetic_multiviewx_scenes): the base of the evidence sweeps (conf/sweep/density.yaml,
# cameras.yaml, masks.yaml), whose intervals include seed variance (`pvhdet collect`).
defaults:
  - ablation_multiviewx
  - override /data: synthetic_multiviewx_scenes

