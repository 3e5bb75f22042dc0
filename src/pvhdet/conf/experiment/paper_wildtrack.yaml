# @package _global_
# The paper's Wildtrack recipe (for a GPU): 720 x 1280 input, ImageNet ResNet-18 encoder and
# decoder, PVH from Mask R-CNN silhouettes fused by multiply-and-concatenate. Where the paper is
# silent the values are those of the code it builds on (TrackTacular); every setting and its
# source: experiments/paper_recipe.md. Trains on all 360 training frames (no validation split)
# and tests the last checkpoint on the last 40 frames.
# Needs `data.root=/path/to/Wildtrack` and `pvhdet silhouettes source=maskrcnn ...` first.
defaults:
  - override /data: wildtrack
  - override /trainer: gpu
  - override /occupancy: pvh
  - override /fusion: mult_concat

data:
  input_size: [720, 1280]
  scale_range: [0.8, 1.2]
  world_shift_cells: 0.25
  bev_sigma_cells: 1.5
  image_sigma: 1.5
  train_fraction: 0.9
  val_fraction: 0.0
  batch_size: 2
  num_workers: 8
encoder: {pretrained: imagenet, out_channels: 128, frozen_bn: true}
grid: {cell: 0.1, z_range: [0.0, 2.0], nz: 4}
decoder: {pretrained: imagenet, out_channels: 256, frozen_bn: true}
model:
  bev_channels: 256
  head_channels: 128
  head_norm: instance
  optimizer: {lr: 1.0e-3, weight_decay: 0.0}
  loss: {w_center: 10.0, w_offset: 10.0, w_img_center: 1.0, w_img_foot: 1.0, learned_uncertainty: true, image_per_view: true, offset_axes: sum}
trainer:
  max_epochs: 30
  accumulate_grad_batches: 8
  gradient_clip_val: 0.5
  precision: auto         # bf16-mixed where the hardware has native bf16 (pvhdet.hardware), else 32-true
