"""The hand-made scene of the lifter and occupancy tests: three look-at cameras around a 4 m ring, BEV grids."""

from __future__ import annotations

import numpy as np
import torch

from pvhdet.geometry import Camera, WorldGrid

SIZE = (64, 96)  # network input H x W


BEV = WorldGrid(origin=(-2.0, -2.0), cell=0.2, nx=20, ny=20)  # all inside the cameras' ring


WIDE = WorldGrid(origin=(-6.0, -6.0), cell=0.6, nx=20, ny=20)  # reaches behind the cameras


def rig(depth_signs=(1, 1, 1)):
    cams = [
        Camera.look_at(f"c{i}", (4 * np.cos(a), 4 * np.sin(a), 2.5), (0, 0, 0.8), 60.0, SIZE, s)
        for i, (a, s) in enumerate(zip(np.deg2rad([0, 120, 240]), depth_signs))
    ]
    P = torch.tensor(np.stack([c.pix_T_world for c in cams]), dtype=torch.float32)[None]  # 1 x V x 3 x 4
    sign = torch.tensor([[c.depth_sign for c in cams]], dtype=torch.float32)
    return cams, P, sign
