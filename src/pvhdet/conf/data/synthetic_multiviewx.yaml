# Synthetic data rendered on the real MultiviewX rig (6 cameras, 40 walkers),
# written in the MultiviewX layout; rendered the first time it is needed.
_target_: pvhdet.data.datamodule.MultiviewDataModule
root: ${paths.data_dir}/synthetic_multiviewx
format: multiviewx
num_views: 6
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
synth: {rig: multiviewx, frames: 400, image_scale: 0.25, seed: 0}
