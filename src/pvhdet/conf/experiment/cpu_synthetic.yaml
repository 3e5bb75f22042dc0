# @package _global_
# The CPU configuration: synthetic Wildtrack rig (7 real cameras, real annotated positions),
# 144 x 256 input, 20 cm BEV cells, 64-channel model, bf16. Silhouettes: the rendered masks with
# Mask R-CNN-like errors (misses, boundary noise, false blobs), so the PVH is not given perfect
# masks. About 5 min per epoch on 2 cores.
defaults:
  - override /data: synthetic_wildtrack

data:
  input_size: [144, 256]
  bev_cell: 0.2
  num_workers: 2
  mask_errors: maskrcnn_like
encoder: {out_channels: 64}
lifter: {nz: 4}
decoder: {out_channels: 64}
model: {bev_channels: 64}
trainer:
  max_epochs: 3
  precision: bf16-mixed
