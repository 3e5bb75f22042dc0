# 3D feature pulling (the paper): voxel centres projected into every view, mean over valid views.
_target_: pvhdet.models.lifter.FeaturePullingLifter
# bev (the BEV grid) is passed at build time from the data
z_range: [0.0, 2.0]
nz: 4
cache_plans: true
