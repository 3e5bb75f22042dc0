# `pvhdet silhouettes source=<maskrcnn|background|boxes|learned> data=<wildtrack|multiviewx|generic> data.root=<dir>`
# Resumable: masks already on disk are kept (refused when written with other options); writes are atomic.
defaults:
  - _self_
  - paths: default
  - grid: default
  - data: wildtrack
  - hydra: default
task_name: silhouettes
source: maskrcnn
batch_size: 4
# The source's options (null: the source's default; `+options.<name>=` for any other option):
#   maskrcnn: weights (coco | /path/maskrcnn.pth), device, score_threshold
#   background: method (online | mog2 | knn)
#   learned: ckpt_path (a checkpoint trained with model.silhouette_head=true), threshold (0.5), device,
#            norm_stats (running | frame: each frame's views normalised by their own BatchNorm statistics)
options:
  ckpt_path: null
  threshold: null
  device: null
  weights: null
  score_threshold: null
  method: null
  norm_stats: null
hydra:
  output_subdir: null
