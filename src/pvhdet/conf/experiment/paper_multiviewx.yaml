# @package _global_
# The paper's MultiviewX recipe: the Wildtrack recipe (paper_wildtrack.yaml) on MultiviewX's
# 6 cameras, 160 x 250 BEV cells of 10 cm with 2 height levels over 0-2 m, 50 epochs
# (TrackTacular's d_multiviewx.yml). The paper's ablations (its Tables 2 and 3) use this recipe.
# Needs `data.root=/path/to/MultiviewX` and `pvhdet silhouettes source=maskrcnn ...` first.
defaults:
  - paper_wildtrack
  - override /data: multiviewx

grid: {nz: 2}
trainer:
  max_epochs: 50
