# @package _global_
# The CPU configuration: synthetic Wildtrack rig (7 real cameras, real annotated positions),
# 144 x 256 input, 20 cm BEV cells, 64-channel model, bf16 where the CPU has it natively. Silhouettes: the rendered masks with
# Mask R-CNN-like errors (misses, boundary noise, false blobs), so the PVH is not given perfect
# masks. 2 epochs over the 324 training frames: about 4 min an epoch on 2 cores (`pvhdet demo`
# trains its two models side by side, one core each).
defaults:
  - override /data: synthetic_wildtrack

data:
  input_size: [144, 256]
  num_workers: 1
  mask_errors: maskrcnn_like
encoder: {out_channels: 64}
grid: {cell: 0.2, nz: 4}
decoder: {out_channels: 64}
model: {bev_channels: 64}
trainer:
  max_epochs: 2
  precision: auto         # bf16-mixed where the hardware has native bf16 (pvhdet.hardware), else 32-true
