# Synthetic data rendered on the real Wildtrack rig (7 cameras, real annotated positions),
# written in the Wildtrack layout; rendered the first time it is needed.
_target_: pvhdet.data.datamodule.MultiviewDataModule
root: ${paths.data_dir}/synthetic_wildtrack
format: wildtrack
num_views: 7
input_size: [144, 256]
bev_cell: 0.2
train_fraction: 0.9
val_fraction: 0.1
max_frames: null
batch_size: 1
num_workers: 2
scale_range: [0.8, 1.2]
translation_noise_m: 0.0
augment: true
silhouettes: rendered
mask_errors: null
bev_sigma_cells: 1.0
image_sigma: 1.0
max_objects: 128
seed: ${seed}
synth: {rig: wildtrack, frames: 400, image_scale: 0.25, seed: 0}
