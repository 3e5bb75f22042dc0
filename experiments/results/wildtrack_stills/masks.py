"""The learned silhouette head's masks on the 7 real Wildtrack stills, tinted over each photograph.

    python experiments/results/wildtrack_stills/masks.py <stills dataset> <out.jpg>

``<stills dataset>`` is the stills laid out as a one-frame Wildtrack dataset whose masks were
written by ``pvhdet silhouettes source=learned`` (README here: the commands); the figure is for
the eye only (the stills have no annotations, so nothing is measured on them).
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.data.images import read_image
from pvhdet.data.masks import read_mask, silhouette_path

TILE_WIDTH = 480  # pixels per photograph in the figure
TINT = np.array([0, 0, 255], np.float32)  # BGR red where the head says person


def overlay(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``image`` (H x W x 3 BGR) with the pixels of ``mask`` (H x W bool: person) tinted red."""
    out = image.astype(np.float32)
    out[mask] = 0.45 * out[mask] + 0.55 * TINT
    return out.astype(np.uint8)


def main(root: Path, out: Path) -> None:
    index = load_index(root, resolve_layout(root, "generic"))
    frame = index.frames[0]
    tiles = []
    for view in range(index.num_views):
        image = read_image(index.image_paths[frame][view], index.image_size)  # H x W x 3 BGR
        mask = read_mask(silhouette_path(root, index.layout, "learned", view, frame), index.image_size)  # H x W in [0, 1]
        tile = overlay(image, mask >= 0.5)
        tiles.append(cv2.resize(tile, (TILE_WIDTH, TILE_WIDTH * image.shape[0] // image.shape[1]), interpolation=cv2.INTER_AREA))
    tiles += [np.zeros_like(tiles[0])] * (-len(tiles) % 4)
    rows = [np.concatenate(tiles[i : i + 4], axis=1) for i in range(0, len(tiles), 4)]
    cv2.imwrite(str(out), np.concatenate(rows, axis=0), [cv2.IMWRITE_JPEG_QUALITY, 85])


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
