# Synthetic data rendered on the real MultiviewX rig (6 real cameras, 40 simulated walkers),
# written in the MultiviewX layout under data_dir the first time it is needed.
defaults:
  - multiviewx
  - _self_
root: ${paths.data_dir}/synthetic_multiviewx
silhouettes: rendered
synth: {_target_: pvhdet.simulator.SyntheticDataset, rig: multiviewx, frames: 400, image_scale: 0.25, seed: 0}
