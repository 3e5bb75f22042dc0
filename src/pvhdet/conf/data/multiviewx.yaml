# The real MultiviewX dataset: `data.root=/path/to/MultiviewX` (Image_subsets, annotations_positions,
# calibrations). Silhouettes from `pvhdet silhouettes source=maskrcnn data=multiviewx data.root=...`.
defaults:
  - base
  - _self_
format: multiviewx
num_views: 6
