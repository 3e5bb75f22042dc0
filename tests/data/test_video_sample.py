"""`CameraStream.sample`: frames spread over a camera's image folder or video, the background
subtractor's warm-up (`pvhdet video background.warmup_frames`)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pvhdet.data.video import CameraStream, evenly_spaced

FRAMES = 20


def level(index: int) -> int:
    """The grey level frame ``index`` is filled with: 10 apart, so a codec's noise cannot confuse two."""
    return 10 + 10 * index


def frame_of(image: np.ndarray) -> int:
    return int(round((image.mean() - 10) / 10))


@pytest.fixture(scope="module")
def sources(tmp_path_factory):
    """The same 20 frames (64 x 48, frame i filled with ``level(i)``) as an image folder and an mp4."""
    root = tmp_path_factory.mktemp("camera")
    (root / "C1").mkdir()
    writer = cv2.VideoWriter(str(root / "C1.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 5.0, (64, 48))
    for i in range(FRAMES):
        image = np.full((48, 64, 3), level(i), np.uint8)
        cv2.imwrite(str(root / "C1" / f"{i:08d}.png"), image)
        writer.write(image)
    writer.release()
    return root / "C1", root / "C1.mp4"


def test_evenly_spaced_positions():
    assert evenly_spaced(20, 5) == [0, 5, 10, 14, 19]  # np.linspace(0, 19, 5) = 0, 4.75, 9.5, 14.25, 19
    assert evenly_spaced(3, 10) == [0, 1, 2]  # never more than there are
    assert evenly_spaced(20, 1) == [0] and evenly_spaced(20, 0) == [] and evenly_spaced(0, 5) == []


@pytest.mark.parametrize("kind", ["folder", "mp4"])
def test_sample_reads_the_frames_spread_over_the_camera(sources, kind):
    stream = CameraStream(sources[0] if kind == "folder" else sources[1])
    assert [frame_of(image) for image in stream.sample(5)] == [0, 5, 10, 14, 19]
    assert [frame_of(image) for image in stream.sample(3, within=10)] == [0, 4, 9]  # the first 10 frames only
    assert [frame_of(image) for image in stream.sample(50)] == list(range(FRAMES))
