"""The resumable driver: 'rendered' is checked, not computed; a killed run resumes without corrupt files."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from pvhdet.data.formats import load_index
from pvhdet.data.masks import read_mask, silhouette_path, write_mask_atomic
from pvhdet.errors import DatasetError
from pvhdet.silhouettes import compute_silhouettes
from tests.toy_rig import CAL_SIZE, IMG_SIZE, LAYOUT, SMALL_MASKRCNN, build_dataset, png_files


def test_rendered_source_is_checked_not_computed(tmp_path):
    build_dataset(tmp_path, frames=2, people=2, images=False)
    index = load_index(tmp_path, LAYOUT)
    with pytest.raises(DatasetError, match="4 of 4 rendered masks are missing"):
        compute_silhouettes(index, "rendered", progress=False)
    for v in range(2):
        for f in index.frames:
            write_mask_atomic(silhouette_path(tmp_path, LAYOUT, "rendered", v, f), np.zeros(CAL_SIZE, np.uint8))
    assert compute_silhouettes(index, "rendered", progress=False) == 0
    with pytest.raises(ValueError, match="unknown silhouette source"):
        compute_silhouettes(index, "sam", progress=False)


def test_interrupted_run_resumes_without_corrupt_files(tmp_path, weights_file, one_thread):
    frames = 8
    build_dataset(tmp_path, frames=frames, people=2, seed=4)
    script = textwrap.dedent(
        f"""
        from pvhdet.data.formats import load_index, resolve_layout
        from pvhdet.silhouettes import compute_silhouettes
        root = {str(tmp_path)!r}
        index = load_index(root, resolve_layout(root, "generic"))
        compute_silhouettes(index, "maskrcnn", batch_size=1, progress=False, weights={str(weights_file)!r},
                            score_threshold=0.0, **{SMALL_MASKRCNN!r})
        """
    )
    log = tmp_path / "child.log"
    with open(log, "wb") as err:
        env = dict(os.environ, OMP_NUM_THREADS="1")
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=err, env=env)
    deadline = time.monotonic() + 90
    try:
        while len(png_files(tmp_path, "maskrcnn")) < 4 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        proc.kill()  # SIGKILL
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, f"run ended before it could be killed: {log.read_text()[-2000:]}"
    before = {p: p.read_bytes() for p in png_files(tmp_path, "maskrcnn")}
    assert 4 <= len(before) < 2 * frames
    for p in before:
        read_mask(p, IMG_SIZE)  # every mask on disk is complete
    leftover = tmp_path / "silhouettes" / "maskrcnn" / "C1" / ".00000003.png.x1y2z3.tmp"
    leftover.write_bytes(b"half a png")

    index = load_index(tmp_path, LAYOUT)
    kwargs = dict(weights=weights_file, score_threshold=0.0, **SMALL_MASKRCNN)
    written = compute_silhouettes(index, "maskrcnn", batch_size=4, progress=False, **kwargs)
    after = png_files(tmp_path, "maskrcnn")
    assert written == 2 * frames - len(before)
    assert after == sorted(silhouette_path(tmp_path, LAYOUT, "maskrcnn", v, f) for v in range(2) for f in range(frames))
    assert all(p.read_bytes() == data for p, data in before.items())  # nothing overwritten
    assert all(read_mask(p, IMG_SIZE).shape == IMG_SIZE for p in after)
    assert not list((tmp_path / "silhouettes").rglob("*.tmp"))
