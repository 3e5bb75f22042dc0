# The real Wildtrack dataset: `data.root=/path/to/Wildtrack` (Image_subsets, annotations_positions,
# calibrations). Silhouettes from `pvhdet silhouettes source=maskrcnn data=wildtrack data.root=...`.
defaults:
  - base
  - _self_
format: wildtrack
num_views: 7
