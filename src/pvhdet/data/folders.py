"""Several dataset folders read as one dataset: frame ids that never collide, and one sample list.

A DataModule over K folders (``data.root`` a list of folders, or a ``synth`` node with ``count``)
numbers frame ``f`` of folder ``k`` (in the order given) by :func:`pvhdet.frame_ids.frame_id`:
that id is the batch's ``frame``, and so the frame of every per-frame output (the test's rows,
result files, detections). With one folder the ids are its frame numbers.

The folders must agree on what the model is built for: the positionID grid (the BEV grid) and the
camera count (:func:`check_alike`).
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from itertools import accumulate
from pathlib import Path

from torch.utils.data import Dataset

from pvhdet.data.formats import DatasetIndex
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.frame_ids import FOLDER_STRIDE


def one_folder(root) -> Path:
    """``data.root`` where a command reads one dataset folder; ConfigError for a list of folders."""
    if not isinstance(root, (str, Path)):
        raise ConfigError(f"data.root names {len(root)} folders; this command reads one dataset folder at a time: give data.root=<one folder>")
    return Path(root)


def check_alike(indexes: Sequence[DatasetIndex]) -> None:
    """Raise DatasetError naming the first folder after the first whose positionID grid or camera
    count differs from the first folder's, or (with several folders) whose frame numbers do not
    fit in ``FOLDER_STRIDE``."""
    first = indexes[0]
    for index in indexes[1:]:
        if index.layout.grid != first.layout.grid:
            raise DatasetError(
                index.root, f"its positionID grid {index.layout.grid} differs from {first.root}'s {first.layout.grid} (one model needs one grid)"
            )
        if index.num_views != first.num_views:
            raise DatasetError(index.root, f"it has {index.num_views} cameras, {first.root} has {first.num_views} (one model needs one camera count)")
    for index in indexes if len(indexes) > 1 else ():
        if index.frames and index.frames[-1] >= FOLDER_STRIDE:
            raise DatasetError(index.root, f"frame {index.frames[-1]}: frame numbers of several folders must be below {FOLDER_STRIDE}")


class ConcatFrames(Dataset):
    """The samples of ``parts`` (datasets keyed like :class:`~pvhdet.data.dataset.MultiviewFrames`:
    an index or ``(index, epoch)``) one after the other."""

    def __init__(self, parts: Sequence[Dataset]) -> None:
        self.parts = list(parts)
        self.ends = list(accumulate(len(part) for part in self.parts))  # end (exclusive) of each part's indices

    def __len__(self) -> int:
        return self.ends[-1] if self.ends else 0

    def __getitem__(self, key: int | tuple[int, int]):
        i, epoch = key if isinstance(key, tuple) else (key, 0)
        if not 0 <= i < len(self):
            raise IndexError(f"sample {i} of {len(self)}")
        k = bisect.bisect_right(self.ends, i)
        return self.parts[k][(i - (self.ends[k - 1] if k else 0), epoch)]
