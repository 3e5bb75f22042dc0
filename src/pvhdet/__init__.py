"""pvhdet: multi-view pedestrian detection with a probabilistic visual hull (PVH).

Per-view CNN features are pulled into a 3D voxel volume, weighted by a probabilistic
visual hull built from pedestrian silhouettes, and decoded into a ground-plane
occupancy map. See the README and ``DESIGN.md`` for the architecture.
"""

__version__ = "0.1.0"
