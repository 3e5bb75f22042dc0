"""The boxes source: filled boxes contain every visible foot point at the stored size."""

from __future__ import annotations

import numpy as np

from pvhdet.data.formats import load_index
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.silhouettes import compute_silhouettes
from tests.toy_rig import CAL_SIZE, IMG_SIZE, LAYOUT, build_dataset


def test_box_masks_contain_every_visible_foot_point(tmp_path):
    build_dataset(tmp_path, frames=6, people=8, seed=1)
    index = load_index(tmp_path, LAYOUT)
    assert compute_silhouettes(index, "boxes", progress=False) == 2 * 6
    stored_cams = [cam.resized(*IMG_SIZE) for cam in index.cameras]
    s = IMG_SIZE[0] / CAL_SIZE[0]
    rows, cols = np.mgrid[0 : IMG_SIZE[0], 0 : IMG_SIZE[1]]
    checked = 0
    for f in index.frames:
        ann = index.annotation(f)
        for v, cam in enumerate(stored_cams):
            mask = read_mask(silhouette_path(tmp_path, LAYOUT, "boxes", v, f), IMG_SIZE)
            visible = ~np.isnan(ann.boxes[:, v]).any(axis=1)
            uv, depth = cam.project(np.concatenate([ann.xy, np.zeros((len(ann), 1))], axis=1))
            for n in np.flatnonzero(visible & (depth > 0)):
                c, r = np.rint(uv[n]).astype(int)
                if 0 <= r < IMG_SIZE[0] and 0 <= c < IMG_SIZE[1]:
                    assert mask[r, c] == 1.0, f"frame {f} view {v}: foot of person {n} at ({c}, {r}) outside the box mask"
                    checked += 1
            # Two-sided bound: 1 inside the boxes shrunk by a pixel, 0 beyond a pixel and a half.
            inside = np.zeros(IMG_SIZE, bool)
            near = np.zeros(IMG_SIZE, bool)
            for x0, y0, x1, y1 in ann.boxes[visible, v]:
                a, b, c_, d = (x0 - 0.5) * s - 0.5, (y0 - 0.5) * s - 0.5, (x1 + 0.5) * s - 0.5, (y1 + 0.5) * s - 0.5
                inside |= (cols >= a + 1) & (cols <= c_ - 1) & (rows >= b + 1) & (rows <= d - 1)
                near |= (cols >= a - 1.5) & (cols <= c_ + 1.5) & (rows >= b - 1.5) & (rows <= d + 1.5)
            assert (mask[inside] == 1).all() and (mask[~near] == 0).all()
    assert checked >= 60
