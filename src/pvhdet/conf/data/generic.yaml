# Your own rig: `data.root=<dir>` holding the public layout plus a dataset.yaml (see README).
defaults:
  - base
  - _self_
format: generic
num_views: null            # whatever dataset.yaml lists
