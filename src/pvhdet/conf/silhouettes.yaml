# `pvhdet silhouettes source=<maskrcnn|background|boxes> data=<wildtrack|multiviewx|generic> data.root=<dir>`
# Resumable: masks already on disk are kept; writes are atomic.
defaults:
  - _self_
  - paths: default
  - grid: default
  - data: wildtrack
  - hydra: default
task_name: silhouettes
source: maskrcnn
batch_size: 4
# Source options, e.g. maskrcnn: {weights: coco | /path/maskrcnn.pth, device: cuda, score_threshold: 0.5}
#                      background: {method: mog2 | knn}
options: {}
hydra:
  output_subdir: null
