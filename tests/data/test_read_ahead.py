"""Reader threads of `pvhdet video` (`read_ahead_of`, `SynchronizedStreams.synchronized`): the
same frames in the same order as reading in the caller's thread, errors where they happen, the
producer really running ahead of the consumer, and stopping when the consumer stops."""

from __future__ import annotations

import threading

import cv2
import numpy as np
import pytest

from pvhdet.data.video import SynchronizedStreams, read_ahead_of
from pvhdet.stage_times import StageTimes


def test_items_come_in_order_and_an_error_comes_where_it_happened():
    assert list(read_ahead_of(iter(range(50)), depth=3)) == list(range(50))

    def failing():
        yield from range(5)
        raise ValueError("frame 5 is broken")

    got = []
    with pytest.raises(ValueError, match="frame 5 is broken"):
        for item in read_ahead_of(failing(), depth=2):
            got.append(item)
    assert got == [0, 1, 2, 3, 4]


def test_the_reader_works_ahead_while_the_consumer_holds_an_item():
    """While the consumer still holds item 0, the thread already produces item 1 (read in the
    caller's thread, item 1 would only start after the consumer asks for it: the wait times out)."""
    started = [threading.Event() for _ in range(3)]

    def frames():
        for i in range(3):
            started[i].set()
            yield i

    items = read_ahead_of(frames(), depth=2)
    assert next(items) == 0
    assert started[1].wait(timeout=10)
    assert list(items) == [1, 2]


def test_closing_early_stops_the_thread_and_closes_the_source():
    closed = threading.Event()

    def endless():
        try:
            i = 0
            while True:
                yield i
                i += 1
        finally:
            closed.set()

    items = read_ahead_of(endless(), depth=2, name="endless reader")
    assert [next(items) for _ in range(3)] == [0, 1, 2]
    items.close()
    assert closed.is_set()
    assert not any(t.name == "endless reader" for t in threading.enumerate())


def write_folders(root, missing: tuple[str, int]) -> list:
    """Three cameras x 12 frames (frame i of camera c filled with 10 i + c), one image missing."""
    sources = []
    for c, cam in enumerate(("C1", "C2", "C3")):
        (root / cam).mkdir()
        for i in range(12):
            if (cam, i) != missing:
                cv2.imwrite(str(root / cam / f"{i:08d}.png"), np.full((8, 8, 3), 10 * i + c, np.uint8))
        sources.append(root / cam)
    return sources


@pytest.mark.parametrize("read_ahead", [0, 1, 4])
def test_synchronized_frames_are_the_same_with_reader_threads(tmp_path, read_ahead):
    """The frame missing in one camera is skipped for all and reported either way; ``prepare``
    sees (camera, frame index, image) and its result is what the frame holds."""
    sources = write_folders(tmp_path, missing=("C2", 7))
    plain = SynchronizedStreams(sources)
    want = [(f.index, [int(im[0, 0, 0]) for im in f.images]) for f in plain]
    assert [i for i, _ in want] == [i for i in range(12) if i != 7]
    assert all(levels == [10 * i + c for c in range(3)] for i, levels in want)

    streams, times = SynchronizedStreams(sources), StageTimes()
    got = [(f.index, f.images) for f in streams.synchronized(lambda c, i, im: (c, i, int(im[0, 0, 0])), read_ahead, times)]
    assert got == [(i, [(c, i, level) for c, level in enumerate(levels)]) for i, levels in want]
    assert streams.problems == plain.problems and any("frame 7" in p and "C2" in p for p in streams.problems)
    assert times.seconds()["decode"] > 0


def test_stage_times_add_up_over_calls_and_threads():
    times = StageTimes()
    barrier = threading.Barrier(4)

    def work():
        barrier.wait()
        with times("stage"):
            threading.Event().wait(0.05)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    with times("other"):
        pass
    seconds = times.seconds()
    assert list(seconds) == ["stage", "other"]
    assert seconds["stage"] >= 4 * 0.05 * 0.9  # four overlapping 50 ms blocks count four times
