# 3D feature pulling (the paper): voxel centres projected into every view, mean over valid views.
_target_: pvhdet.models.lifter.FeaturePullingLifter
# grid (the voxel grid: the data's BEV grid, the grid config's z_range and nz) is passed at build time
cache_plans: true
