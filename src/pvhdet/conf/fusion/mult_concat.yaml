# [F, F * O]: the weighted features beside the originals (the paper's "Mult & Concat PVH", its best).
_target_: pvhdet.models.fusion.MultConcatFusion
_partial_: true   # built with the feature and occupancy channels
