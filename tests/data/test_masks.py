"""The mask store: paths of the silhouette files, writing and reading masks, and the errors for unusable ones."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pvhdet.data.formats import Layout
from pvhdet.data.masks import read_mask, silhouette_path, write_mask_atomic
from pvhdet.errors import DatasetError
from tests.toy_rig import CAL_SIZE, IMG_SIZE, LAYOUT


def test_silhouette_path_uses_image_folder_and_png_name(tmp_path):
    layout = Layout(
        name="x",
        camera_names=("a", "b"),
        image_dirs=("C1", "Cam2"),
        grid=LAYOUT.grid,
        calibration_size=CAL_SIZE,
        image_digits=4,
        image_ext=".jpg",
    )
    assert silhouette_path(tmp_path, layout, "boxes", 1, 7) == tmp_path / "silhouettes" / "boxes" / "Cam2" / "0007.png"
    with pytest.raises(ValueError, match="view 2"):
        silhouette_path(tmp_path, layout, "boxes", 2, 7)


def test_write_then_read_mask_round_trip_and_errors(tmp_path):
    mask = np.random.default_rng(0).integers(0, 256, IMG_SIZE, dtype=np.uint8)
    path = tmp_path / "a" / "m.png"
    write_mask_atomic(path, mask)
    assert np.array_equal(read_mask(path, IMG_SIZE), mask.astype(np.float32) / 255)
    assert [p.name for p in path.parent.iterdir()] == ["m.png"]  # no temp file left
    with pytest.raises(DatasetError, match="m.png.*expected 161x120"):
        read_mask(path, (120, 161))
    truncated = tmp_path / "t.png"
    truncated.write_bytes(path.read_bytes()[:60])
    with pytest.raises(DatasetError, match="t.png.*not a readable"):
        read_mask(truncated, IMG_SIZE)
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((*IMG_SIZE, 3), np.uint8))
    with pytest.raises(DatasetError, match="rgb.png.*single-channel"):
        read_mask(tmp_path / "rgb.png", IMG_SIZE)
    with pytest.raises(ValueError, match="uint8"):
        write_mask_atomic(tmp_path / "f.png", mask.astype(np.float32))
