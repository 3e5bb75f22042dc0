"""Wall seconds per named stage of a loop, added up over calls and threads."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager


class StageTimes:
    """``with times("model"): ...`` adds the block's wall seconds to stage ``model``. Safe to use
    from several threads at once; a stage timed in N threads at once sums their N durations."""

    def __init__(self) -> None:
        self._seconds: dict[str, float] = {}
        self._lock = threading.Lock()

    @contextmanager
    def __call__(self, stage: str) -> Iterator[None]:
        start = time.perf_counter()
        try:
            yield
        finally:
            took = time.perf_counter() - start
            with self._lock:
                self._seconds[stage] = self._seconds.get(stage, 0.0) + took

    def seconds(self) -> dict[str, float]:
        """Seconds per stage, in the order the stages were first timed."""
        with self._lock:
            return dict(self._seconds)
