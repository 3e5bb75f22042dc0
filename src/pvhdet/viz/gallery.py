"""The domain randomization gallery: randomized synthetic frames beside a realistic frame.

``python -m pvhdet.viz.gallery --real <a frame of the target domain> --out <png>`` renders a
3 x 3 grid of fully randomized views (:data:`TILES`: MultiviewX-rig scenes and random rigs, each
its own seed) and puts the given frame beside it, for the eye only: nothing is measured on it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np
from matplotlib.figure import Figure

from pvhdet.errors import DatasetError
from pvhdet.simulator import DomainRandomization, FrameRenderer, build_scene, ground_texel, image_size_for, load_rig
from pvhdet.viz.save import save_figure

TILES = (  # (rig, seed, view): three MultiviewX-rig scenes, six random one-camera rigs
    ("multiviewx", 0, 0), ("multiviewx", 1, 2), ("multiviewx", 2, 4),
    ("random", 3, 0), ("random", 4, 0), ("random", 5, 0), ("random", 6, 0), ("random", 7, 0), ("random", 8, 0),
)  # fmt: skip
IMAGE_SCALE = 0.25  # of the rigs' calibration size, as the packaged synthetic datasets


def render_tile(rig_name: str, seed: int, view: int, randomize: DomainRandomization, frame: int = 1) -> np.ndarray:
    """View ``view`` of frame ``frame`` of the ``randomize``d scene of rig ``rig_name`` and ``seed``
    (H x W x 3 uint8 RGB; ``random`` rigs have one camera)."""
    rig = load_rig(rig_name, ring_cameras=1, seed=seed)
    scene = build_scene(rig, frame + 1, seed, texel=ground_texel(IMAGE_SCALE), randomize=randomize)
    image = FrameRenderer(scene, image_size_for(rig.layout.calibration_size, IMAGE_SCALE)).render(frame).images[view]
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def gallery_figure(tiles: list[np.ndarray], path: Path, real: np.ndarray | None = None, real_title: str = "") -> Path:
    """The tiles (RGB images, 3 x 3) in a grid and, if given, ``real`` (RGB) beside it, saved to ``path``."""
    rows, cols = 3, (len(tiles) + 2) // 3
    extra = 2 if real is not None else 0
    fig = Figure(figsize=(2.4 * (cols + extra), 1.45 * rows + 0.4))
    grid = fig.add_gridspec(rows, cols + extra)
    for i, tile in enumerate(tiles):
        ax = fig.add_subplot(grid[i // cols, i % cols])
        ax.imshow(tile)
        ax.axis("off")
    if real is not None:
        ax = fig.add_subplot(grid[:, cols:])
        ax.imshow(real)
        ax.set_title(real_title, fontsize=8)
        ax.axis("off")
    return save_figure(fig, path, title="domain-randomized synthetic frames (randomize=full)")


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/domain_randomization.png"))
    parser.add_argument("--real", type=Path, default=None, help="a frame of the target domain to show beside the gallery")
    args = parser.parse_args(argv)
    real = None
    if args.real is not None:
        real = cv2.imread(str(args.real), cv2.IMREAD_COLOR)
        if real is None:
            raise DatasetError(args.real, "cannot be read as an image")
        real = cv2.cvtColor(real, cv2.COLOR_BGR2RGB)
    full = DomainRandomization.preset("full")
    tiles = [render_tile(rig, seed, view, full) for rig, seed, view in TILES]
    path = gallery_figure(tiles, args.out, real, f"target domain: {args.real.parent.name}/{args.real.name}" if args.real else "")
    print(f"gallery at {path}")
    return path


if __name__ == "__main__":
    main()
