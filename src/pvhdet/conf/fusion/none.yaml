# The baseline: the feature volume alone (no occupancy volume is built).
_target_: pvhdet.models.fusion.NoFusion
_partial_: true   # built with the feature and occupancy channels
