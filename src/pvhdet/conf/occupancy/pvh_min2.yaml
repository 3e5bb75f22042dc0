# The PVH (pvh.yaml) where at least 2 valid views see a voxel: no phantom volume from one camera's
# silhouette cone alone (the row beyond the paper in the hull sweep).
defaults:
  - pvh
  - _self_
min_views: 2
