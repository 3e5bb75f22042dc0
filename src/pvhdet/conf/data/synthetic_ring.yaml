# A small custom rig: 4 cameras around a 12 x 12 m square, read through its dataset.yaml.
defaults:
  - generic
  - _self_
root: ${paths.data_dir}/synthetic_ring
num_views: 4
silhouettes: rendered
synth: {_target_: pvhdet.simulator.SyntheticDataset, rig: ring, frames: 60, image_scale: 0.25, seed: 0, ring_cameras: 4}
