# @package _global_
# transfer_multiviewx_32x12 with each scene twice as long (README "Pixels it has never seen", "32
# scenes of 25 frames"): the same 32 randomized scenes (scene k seeded 200 + k) at 25 frames,
# scenes 0-30 trained (775 frames, so also twice the steps of 3 epochs), scene 31 the held-out
# synthetic test, input 208 x 368. Its baseline, seeds 1 and 2, beat 32 x 12 on the 8 x 50
# recipe's held-out scene 7 beyond the two-seed interval (+6.6 MODA); on the realistic frames it
# does not (multiviewx_houyz_dev -1.4 over the seeds). About 74 min of training on 2 CPU cores.
#   pvhdet fit experiment=transfer_multiviewx_32x25 [fusion=none occupancy=none] seed=1
defaults:
  - transfer_multiviewx_32x12

data:
  root: ${paths.data_dir}/synthetic_multiviewx_dr_32x25
  synth: {frames: 25}
