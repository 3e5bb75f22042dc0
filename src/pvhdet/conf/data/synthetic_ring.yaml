# A small custom rig: 4 cameras around a 12 x 12 m square, read through its dataset.yaml.
defaults:
  - synthetic_wildtrack
  - _self_
root: ${paths.data_dir}/synthetic_ring
format: generic
num_views: 4
synth: {rig: ring, frames: 60, image_scale: 0.25, seed: 0, ring_cameras: 4}
