# [F, O]: the occupancy volume as one more channel (the paper's "Concat PVH").
_target_: pvhdet.models.fusion.ConcatFusion
_partial_: true   # built with the feature and occupancy channels
