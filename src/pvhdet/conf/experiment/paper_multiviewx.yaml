# @package _global_
# The paper's MultiviewX setting (for a GPU): 720 x 1280 input, ImageNet ResNet-18, 10 cm BEV,
# Adam + one-cycle (peak 1e-3), PVH from Mask R-CNN silhouettes fused by multiply-and-concatenate.
# Needs `data.root=/path/to/MultiviewX` and `pvhdet silhouettes source=maskrcnn ...` first.
defaults:
  - override /data: multiviewx
  - override /trainer: gpu
  - override /occupancy: pvh
  - override /fusion: mult_concat

data:
  input_size: [720, 1280]
  bev_cell: 0.1
  translation_noise_m: 0.05
  num_workers: 8
encoder: {pretrained: imagenet, out_channels: 128}
lifter: {z_range: [0.0, 2.0], nz: 8}
decoder: {pretrained: imagenet, out_channels: 128}
model: {bev_channels: 128}
trainer:
  max_epochs: 10
