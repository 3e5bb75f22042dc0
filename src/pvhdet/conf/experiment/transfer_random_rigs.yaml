# @package _global_
# Transfer across rigs (README "Pixels it has never seen"): transfer_multiviewx's training
# (domain randomization, strong per-view photometric augmentation, a silhouette head, 3 epochs)
# on 8 random 6-camera rigs around MultiviewX's area instead of the MultiviewX rig itself (rig k
# drawn and rendered with seed + k; rigs 0-6 train, rig 7 is the held-out synthetic test). No
# training rig is the MultiviewX rig, so testing on the realistic MultiviewX-scene frames asks
# whether a model trained across rigs works on a rig it has never seen.
#   pvhdet fit experiment=transfer_random_rigs [fusion=none occupancy=none] seed=0
defaults:
  - transfer_multiviewx
  - /randomize@data.synth.randomize: full
  - override /data: synthetic_random_rigs

data:
  root: ${paths.data_dir}/synthetic_random_rigs_dr
