"""Cameras, ground-plane grids and voxel grids. Units are metres, world z is up, ground at z=0."""

from pvhdet.geometry.camera import (
    Camera,
    crop_intrinsics,
    project_points,
    scale_intrinsics,
    stack_projections,
)
from pvhdet.geometry.grid import VoxelGrid, WorldGrid

__all__ = [
    "Camera",
    "VoxelGrid",
    "WorldGrid",
    "crop_intrinsics",
    "project_points",
    "scale_intrinsics",
    "stack_projections",
]
