"""The resumable driver: precompute one silhouette source for a whole dataset.

:func:`compute_silhouettes` skips masks that already exist (a run can be interrupted at any point
and restarted), never overwrites a file, and writes each mask atomically
(:func:`pvhdet.data.masks.write_mask_atomic`); it deletes temporaries of killed runs when it
starts (it assumes one writer per source folder at a time).

A source is a generator ``(index, todo, **kwargs) -> iterator of (view, frame, uint8 H x W)``
that yields every ``(view, frame)`` of ``todo`` once: ``maskrcnn`` (:mod:`.maskrcnn`),
``background`` (:mod:`.background`) and ``boxes`` (:mod:`.boxes`). ``rendered`` masks are
written by the simulator and can only be checked for, not computed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from pvhdet.atomic import remove_temporaries
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.masks import SOURCES, mask_size, silhouette_path, write_manifest, write_mask_atomic
from pvhdet.errors import DatasetError
from pvhdet.silhouettes.background import background_masks
from pvhdet.silhouettes.boxes import box_masks
from pvhdet.silhouettes.maskrcnn import maskrcnn_masks

MaskSource = Callable[..., Iterator[tuple[int, int, np.ndarray]]]
PRODUCERS: dict[str, MaskSource] = {"maskrcnn": maskrcnn_masks, "background": background_masks, "boxes": box_masks}


def compute_silhouettes(
    index: DatasetIndex,
    source: str,
    batch_size: int = 4,
    progress: bool = True,
    **source_kwargs,
) -> int:
    """Write the ``source`` mask of every frame and view of ``index`` that is not on disk yet.

    Returns the number of masks written. ``batch_size`` is the number of images per forward
    pass for ``maskrcnn``; the other sources stream one image at a time. ``source_kwargs`` go
    to the source (see :func:`.maskrcnn.maskrcnn_masks`, :func:`.background.background_masks`,
    :func:`.boxes.box_masks`). Asking for ``rendered`` checks that those masks exist.
    """
    if source not in SOURCES:
        raise ValueError(f"unknown silhouette source {source!r}; expected one of {', '.join(SOURCES)}")
    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    layout = index.layout
    paths = {(v, f): silhouette_path(index.root, layout, source, v, f) for v in range(layout.num_views) for f in index.frames}
    todo = [key for key, path in paths.items() if not path.is_file()]
    if source == "rendered":
        if todo:
            raise DatasetError(
                paths[todo[0]],
                f"{len(todo)} of {len(paths)} rendered masks are missing; 'rendered' masks are written by the "
                "simulator (pvhdet.simulator) and cannot be computed here",
            )
        return 0
    for folder in sorted({p.parent for p in paths.values()}):
        remove_temporaries(folder)
    write_manifest(index.root, source, source_kwargs)
    if not todo:
        return 0
    kwargs = dict(source_kwargs, batch_size=batch_size) if source == "maskrcnn" else source_kwargs
    size = mask_size(index)
    written = 0
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, disable=not progress) as bar:
        task = bar.add_task(f"silhouettes/{source}", total=len(todo))
        for view, frame, mask in PRODUCERS[source](index, todo, **kwargs):
            if mask.shape != size:
                raise RuntimeError(f"source {source!r} produced a {mask.shape} mask, expected {size}")
            path = paths[(view, frame)]
            if not path.exists():  # never overwrite, even a file that appeared meanwhile
                write_mask_atomic(path, mask)
                written += 1
            bar.advance(task)
    return written
