"""Cameras, ground-plane grids and voxel grids. Units are metres, world z is up, ground at z=0."""

from pvhdet.geometry.camera import (
    Camera,
    cropped_T_image,
    project_points,
    resized_T_image,
    stack_projections,
)
from pvhdet.geometry.grid import VoxelGrid, WorldGrid

__all__ = [
    "Camera",
    "VoxelGrid",
    "WorldGrid",
    "cropped_T_image",
    "project_points",
    "resized_T_image",
    "stack_projections",
]
