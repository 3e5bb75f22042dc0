# F * O: only occupied voxels keep their features (the paper's "Mult PVH").
_target_: pvhdet.models.fusion.MultFusion
_partial_: true   # built with the feature and occupancy channels
