# Synthetic data rendered on the real Wildtrack rig (7 real cameras, the real annotated people),
# written in the Wildtrack layout under data_dir the first time it is needed. Input sizes are the
# experiment's (cpu_synthetic: 144 x 256).
defaults:
  - wildtrack
  - _self_
root: ${paths.data_dir}/synthetic_wildtrack
silhouettes: rendered
synth: {_target_: pvhdet.simulator.SyntheticDataset, rig: wildtrack, frames: 400, image_scale: 0.25, seed: 0}
