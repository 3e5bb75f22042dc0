# F + F * O: occupied voxels boosted (the paper's "Mult & Add PVH").
_target_: pvhdet.models.fusion.MultAddFusion
_partial_: true   # built with the feature and occupancy channels
