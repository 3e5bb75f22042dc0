"""The domain randomization gallery: a tile is the renderer's own view, the figure gets written,
and a frame that cannot be read stops before anything is rendered."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from pvhdet.errors import DatasetError
from pvhdet.simulator import DomainRandomization, FrameRenderer, build_scene, ground_texel, load_rig
from pvhdet.viz.gallery import IMAGE_SCALE, gallery_figure, main, render_tile


def test_a_tile_is_the_randomized_view_in_rgb():
    full = DomainRandomization.preset("full")
    tile = render_tile("random", 3, 0, full)
    rig = load_rig("random", ring_cameras=1, seed=3)
    scene = build_scene(rig, 2, 3, texel=ground_texel(IMAGE_SCALE), randomize=full)
    bgr = FrameRenderer(scene, tile.shape[:2]).render(1).images[0]
    assert tile.shape == (180, 320, 3)  # the random rig's 720 x 1280 at IMAGE_SCALE
    np.testing.assert_array_equal(tile, bgr[..., ::-1])


def test_the_figure_is_written_with_the_frame_beside_the_tiles(tmp_path):
    rng = np.random.default_rng(0)
    tiles = [rng.integers(0, 255, (18, 32, 3), dtype=np.uint8) for _ in range(9)]
    path = gallery_figure(tiles, tmp_path / "docs" / "g.png", real=rng.integers(0, 255, (54, 96, 3), dtype=np.uint8), real_title="real")
    width, height = Image.open(path).size
    assert width > 2 * height  # a 3 x 3 grid and the frame beside it


def test_an_unreadable_frame_stops_before_rendering(tmp_path):
    (tmp_path / "frame.jpg").write_text("not an image")
    with pytest.raises(DatasetError, match="frame.jpg"):
        main(["--real", str(tmp_path / "frame.jpg"), "--out", str(tmp_path / "g.png")])
    assert not (tmp_path / "g.png").exists()
