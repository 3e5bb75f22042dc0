# The real MultiviewX dataset: `data.root=/path/to/Wildtrack` (Image_subsets, annotations_positions,
# calibrations). Silhouettes from `pvhdet silhouettes source=maskrcnn data=multiviewx data.root=...`.
defaults:
  - synthetic_wildtrack
  - _self_
root: ???
format: multiviewx
num_views: 6
input_size: [720, 1280]
bev_cell: 0.1
silhouettes: maskrcnn
translation_noise_m: 0.05
synth: null
