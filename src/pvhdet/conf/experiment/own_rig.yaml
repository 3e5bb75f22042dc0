# @package _global_
# Your own cameras, no labels: train on synthetic data rendered on your rig (README "Your own
# cameras, no labels"). `pvhdet fit experiment=own_rig rig=<folder with dataset.yaml and
# calibrations/> [data.root=<where pvhdet synth wrote it>]`; the dataset is rendered there when
# it is missing (same options as `pvhdet synth rig=<folder>`: 60 frames, 10 walkers, 1/4 scale).
# The CPU configuration's model (64 channels, 20 cm BEV cells); set data.input_size to your
# cameras' aspect ratio (multiples of 16; 144 x 256 is 16:9). Silhouettes: the rendered masks
# with Mask R-CNN-like errors, so the PVH learns from imperfect masks like the online background
# masks `pvhdet video` gives it. Images: per-view photometric augmentation (exposure, colour,
# blur, noise, JPEG; data.photometric), since real cameras differ from the renderer and each other.
defaults:
  - override /data: generic

rig: null             # the rig folder (required)
data:
  root: ${paths.data_dir}/synthetic_own_rig
  input_size: [144, 256]
  num_workers: 1
  silhouettes: rendered
  mask_errors: maskrcnn_like
  photometric: default
  synth: {_target_: pvhdet.simulator.SyntheticDataset, rig: "${rig}", frames: 60, image_scale: 0.25, seed: 0, num_people: null, workers: 2, progress: true}
encoder: {out_channels: 64}
grid: {cell: 0.2, nz: 4}
decoder: {out_channels: 64}
model: {bev_channels: 64}
trainer:
  max_epochs: 10
  precision: auto         # bf16-mixed where the hardware has native bf16 (pvhdet.hardware), else 32-true
