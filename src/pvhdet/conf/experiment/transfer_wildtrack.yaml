# @package _global_
# Transfer to real Wildtrack pixels (README "Pixels it has never seen"): transfer_multiviewx's
# recipe (domain randomization, strong per-view photometric augmentation, a silhouette head, 3
# epochs, the last checkpoint tested) on the synthetic Wildtrack rig: 8 randomized scenes of 50
# frames with 24 simulated walkers each (scene k seeded seed + k), scenes 0-6 trained, scene 7 the
# held-out synthetic test. Its BEV grid is Wildtrack's, so it runs on the real Wildtrack stills.
#   pvhdet fit experiment=transfer_wildtrack [fusion=none occupancy=none] seed=0
defaults:
  - transfer_multiviewx
  - override /data: synthetic_wildtrack_dr

data:
  root: ${paths.data_dir}/synthetic_wildtrack_dr_scenes
