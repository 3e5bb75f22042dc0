# The one grid definition (like mmdetection3d's voxel size and point-cloud range): BEV cells of
# `cell` metres over the dataset's ground area (its layout's positionID grid extent) and `nz`
# height levels evenly spanning `z_range` metres. The data draws its targets on the BEV grid, the
# lifter pulls features at the voxel centres (the occupancy volume shares its plan), the decoder
# predicts on the BEV grid; checkpoints store the resulting pvhdet.geometry.VoxelGrid.
cell: 0.1
z_range: [0.0, 2.0]
nz: 4
