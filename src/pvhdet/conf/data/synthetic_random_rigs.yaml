# Synthetic data on 8 random rigs around MultiviewX's 25 x 16 m area: 6 random cameras each
# (heights, distances, tilts, focal lengths spanning the real rigs', see pvhdet.simulator.rigs),
# 40 walkers, 50 frames a rig (400 in all), on MultiviewX's positionID grid, so a model trained
# here has MultiviewX's BEV grid. Written the first time it is needed as root/rig_000 .. rig_007
# (rig k drawn with seed + k; a missing rig is rendered, a partial one resumed). Split by rig:
# rigs 0-6 train (the last 10 % of each validates), rig 7 is the held-out test rig.
defaults:
  - generic
  - _self_
root: ${paths.data_dir}/synthetic_random_rigs
num_views: 6
silhouettes: rendered
split: folders
test_folders: [-1]
synth:
  _target_: pvhdet.simulator.SyntheticDataset
  rig: random
  random_area: multiviewx
  count: 8
  frames: 50
  image_scale: 0.25
  seed: 0
  num_people: 40
  ring_cameras: 6
