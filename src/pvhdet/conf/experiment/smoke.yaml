# @package _global_
# Seconds on a CPU: a tiny 3-camera ring dataset and a tiny model, for tests and CI.
defaults:
  - override /data: synthetic_ring
  - override /logger: csv

data:
  root: ${paths.data_dir}/smoke_ring
  num_views: 3
  input_size: [64, 112]
  num_workers: 0
  synth: {rig: ring, frames: 10, image_scale: 0.1, seed: 0, ring_cameras: 3, workers: 1, progress: false}
encoder: {out_channels: 16}
grid: {cell: 0.4, nz: 2}
decoder: {out_channels: 16}
model: {bev_channels: 16}
trainer:
  max_epochs: 1
  log_every_n_steps: 1
  enable_progress_bar: false
callbacks:
  progress: null
