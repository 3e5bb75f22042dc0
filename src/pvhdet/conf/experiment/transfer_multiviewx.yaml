# @package _global_
# Transfer to pixels it has never seen (README "Pixels it has never seen"): the ablation's CPU
# configuration on the MultiviewX rig, trained on domain-randomized synthetic scenes only (no
# labels, no outside weights) and tested on realistic renders of the MultiviewX scene.
# Data: 8 scenes of 50 frames on the rig (each its own ground, buildings, objects, light and
# walkers: scene k seeded seed + k), every randomization switch on; scenes 0-6 train, scene 7 is
# the held-out synthetic test (no validation split: the last checkpoint is tested). Images get
# strong per-view photometric augmentation; a silhouette head learns the rendered masks, so the
# same checkpoint gives the PVH its silhouettes on stills (`pvhdet silhouettes source=learned`).
#   pvhdet fit experiment=transfer_multiviewx [fusion=none occupancy=none] seed=0
defaults:
  - ablation_multiviewx
  - override /data: synthetic_multiviewx_dr

data:
  root: ${paths.data_dir}/synthetic_multiviewx_dr_scenes
  synth: {count: 8, frames: 50}
  split: folders
  test_folders: [-1]
  val_fraction: 0.0
  photometric: strong
model: {silhouette_head: true}
trainer: {max_epochs: 3}
