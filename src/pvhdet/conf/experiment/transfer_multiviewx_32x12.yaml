# @package _global_
# transfer_multiviewx's recipe on more, shorter scenes at a larger input (README "Pixels it has
# never seen", "32 scenes of 12 frames"): 32 randomized scenes of 12 frames (scene k seeded 200 + k),
# scenes 0-30 trained (372 frames, about the 350 of the 8 x 50 recipe), scene 31 the held-out
# synthetic test, input 208 x 368. Its baseline, seeds 1 and 2, beat the 8 x 50 recipe's at the
# same input on that recipe's held-out scene 7 beyond the two-seed interval.
#   pvhdet fit experiment=transfer_multiviewx_32x12 [fusion=none occupancy=none] seed=1
defaults:
  - transfer_multiviewx

data:
  root: ${paths.data_dir}/synthetic_multiviewx_dr_32x12
  synth: {count: 32, frames: 12, seed: 200}
  input_size: [208, 368]
