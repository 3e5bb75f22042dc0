"""Ground-plane grids (annotation positionIDs, BEV cells) and the voxel grid above them.

A :class:`WorldGrid` of ``nx x ny`` nodes at spacing ``cell`` metres starting at ``origin``
numbers its nodes ``positionID = ix + nx * iy`` with ``x = x0 + cell * ix`` and
``y = y0 + cell * iy`` (the Wildtrack/MultiviewX convention). The same class serves the BEV
grid: BEV cell ``(iy, ix)`` covers ``[x0 + cell*ix, x0 + cell*(ix+1))`` and its centre is at
``+ cell/2``; BEV tensors are laid out ``... x Y x X`` (rows follow world y, columns world x).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch


@dataclass(frozen=True)
class WorldGrid:
    """Regular grid on the ground plane. ``origin`` (x0, y0) and ``cell`` are metres."""

    origin: tuple[float, float]
    cell: float
    nx: int
    ny: int

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) in metres covered by the ``nx x ny`` cells."""
        x0, y0 = self.origin
        return (x0, x0 + self.cell * self.nx, y0, y0 + self.cell * self.ny)

    @property
    def shape(self) -> tuple[int, int]:
        """BEV tensor shape (Y, X)."""
        return (self.ny, self.nx)

    def world_from_position_id(self, ids: np.ndarray) -> np.ndarray:
        """positionIDs (N,) -> world metres N x 2. Raises ValueError for ids off the grid."""
        ids = np.asarray(ids, dtype=np.int64)
        bad = (ids < 0) | (ids >= self.nx * self.ny)
        if bad.any():
            raise ValueError(f"positionID {int(ids[bad][0])} is outside the {self.nx} x {self.ny} grid")
        ix, iy = ids % self.nx, ids // self.nx
        return np.stack([self.origin[0] + self.cell * ix, self.origin[1] + self.cell * iy], axis=-1).astype(np.float64)

    def position_id_from_world(self, xy: np.ndarray) -> np.ndarray:
        """World metres N x 2 -> nearest node's positionID (N,), clipped onto the grid."""
        ij = np.rint(self.cell_from_world(xy)).astype(np.int64)
        ix = np.clip(ij[:, 0], 0, self.nx - 1)
        iy = np.clip(ij[:, 1], 0, self.ny - 1)
        return ix + self.nx * iy

    def cell_from_world(self, xy: np.ndarray) -> np.ndarray:
        """World metres N x 2 -> continuous grid coordinates (ix, iy) N x 2."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return (xy - np.asarray(self.origin)) / self.cell

    def world_from_cell(self, ij: np.ndarray) -> np.ndarray:
        """Continuous grid coordinates (ix, iy) N x 2 -> world metres N x 2."""
        ij = np.asarray(ij, dtype=np.float64).reshape(-1, 2)
        return ij * self.cell + np.asarray(self.origin)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """World metres N x 2 -> bool (N,): inside the extent."""
        x0, x1, y0, y1 = self.extent
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        return (xy[:, 0] >= x0) & (xy[:, 0] < x1) & (xy[:, 1] >= y0) & (xy[:, 1] < y1)

    def with_cell(self, cell: float) -> WorldGrid:
        """The grid over the same extent with cells of ``cell`` metres (BEV resolution)."""
        x0, x1, y0, y1 = self.extent
        nx, ny = int(round((x1 - x0) / cell)), int(round((y1 - y0) / cell))
        if nx < 1 or ny < 1:
            raise ValueError(f"cell {cell} m is larger than the grid extent {self.extent}")
        return WorldGrid(origin=self.origin, cell=cell, nx=nx, ny=ny)


@dataclass(frozen=True)
class VoxelGrid:
    """Voxels over a BEV grid: ``nz`` levels evenly spanning ``z_range`` metres. A run's one grid
    definition: the data draws targets on ``bev``, the lifter samples the voxel centres and the
    occupancy volume shares its plan, the decoder predicts on ``bev``; checkpoints store its
    :meth:`fields`."""

    bev: WorldGrid
    z_range: tuple[float, float]
    nz: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "z_range", (float(self.z_range[0]), float(self.z_range[1])))
        object.__setattr__(self, "nz", int(self.nz))

    def fields(self) -> dict:
        """Plain fields (what a checkpoint's hyper-parameters hold); :meth:`from_fields` inverts it."""
        return {
            "bev": {"origin": list(self.bev.origin), "cell": self.bev.cell, "nx": self.bev.nx, "ny": self.bev.ny},
            "z_range": list(self.z_range),
            "nz": self.nz,
        }

    @classmethod
    def from_fields(cls, fields: dict) -> VoxelGrid:
        bev = fields["bev"]
        return cls(WorldGrid(tuple(bev["origin"]), bev["cell"], bev["nx"], bev["ny"]), tuple(fields["z_range"]), fields["nz"])

    @property
    def shape(self) -> tuple[int, int, int]:
        """(Z, Y, X)."""
        return (self.nz, self.bev.ny, self.bev.nx)

    def centres(self, dtype: torch.dtype = torch.float32, device: torch.device | str = "cpu") -> torch.Tensor:
        """Voxel centres in world metres, Z x Y x X x 3."""
        x0, y0 = self.bev.origin
        c = self.bev.cell
        dz = (self.z_range[1] - self.z_range[0]) / self.nz
        xs = x0 + c * (torch.arange(self.bev.nx, dtype=torch.float64) + 0.5)
        ys = y0 + c * (torch.arange(self.bev.ny, dtype=torch.float64) + 0.5)
        zs = self.z_range[0] + dz * (torch.arange(self.nz, dtype=torch.float64) + 0.5)
        z, y, x = torch.meshgrid(zs, ys, xs, indexing="ij")
        return torch.stack([x, y, z], dim=-1).to(dtype=dtype, device=device)
