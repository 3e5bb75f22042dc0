"""The resumable driver: precompute one silhouette source for a whole dataset.

:func:`compute_silhouettes` skips masks that already exist (a run can be interrupted at any point
and restarted), never overwrites a file, and writes each mask atomically
(:func:`pvhdet.data.masks.write_mask_atomic`); it deletes temporaries of killed runs when it
starts (it assumes one writer per source folder at a time). ``source.json`` records the source's
options, its defaults included; a run that would add masks to ones written with another value of
a recorded option (another checkpoint, another threshold; ``device`` aside) is refused, and one
that finds them all there already leaves them and their manifest as they are, with a warning.

A source is a function ``(index, todo, **kwargs) -> iterator of (view, frame, uint8 H x W)``
that yields every ``(view, frame)`` of ``todo`` once: ``maskrcnn`` (:mod:`.maskrcnn`),
``background`` (:mod:`.background`), ``boxes`` (:mod:`.boxes`) and ``learned`` (:mod:`.learned`,
which checks its checkpoint when called, before the manifest is written). ``rendered`` masks are
written by the simulator and can only be checked for, not computed.
"""

from __future__ import annotations

import inspect
import json
import logging
from collections.abc import Callable, Iterator

import numpy as np
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

from pvhdet.atomic import remove_temporaries
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.masks import SOURCES, manifest_path, mask_size, read_manifest, silhouette_path, write_manifest, write_mask_atomic
from pvhdet.errors import DatasetError
from pvhdet.silhouettes.background import background_masks
from pvhdet.silhouettes.boxes import box_masks
from pvhdet.silhouettes.learned import learned_masks
from pvhdet.silhouettes.maskrcnn import maskrcnn_masks

log = logging.getLogger(__name__)

MaskSource = Callable[..., Iterator[tuple[int, int, np.ndarray]]]
PRODUCERS: dict[str, MaskSource] = {"maskrcnn": maskrcnn_masks, "background": background_masks, "boxes": box_masks, "learned": learned_masks}
BATCHED = ("maskrcnn", "learned")  # the sources that take the driver's batch_size
RUNTIME_OPTIONS = ("device",)  # options that do not change the masks: a resumed run may change them


def recorded_options(producer: MaskSource, kwargs: dict) -> dict:
    """The options ``producer`` runs with, its keyword defaults included, as ``source.json`` stores
    them (JSON values; paths as strings)."""
    defaults = {
        name: p.default
        for name, p in inspect.signature(producer).parameters.items()
        if p.default is not inspect.Parameter.empty and name != "batch_size"
    }
    return json.loads(json.dumps({**defaults, **kwargs}, default=str))


def compute_silhouettes(
    index: DatasetIndex,
    source: str,
    batch_size: int = 4,
    progress: bool = True,
    **source_kwargs,
) -> int:
    """Write the ``source`` mask of every frame and view of ``index`` that is not on disk yet.

    Returns the number of masks written. ``batch_size`` is the number of images per forward
    pass for ``maskrcnn`` and ``learned``; the other sources stream one image at a time.
    ``source_kwargs`` go to the source (see :func:`.maskrcnn.maskrcnn_masks`,
    :func:`.background.background_masks`, :func:`.boxes.box_masks`, :func:`.learned.learned_masks`).
    Asking for ``rendered`` checks that those masks exist. Adding to masks written with other
    options (``source.json``) is refused.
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
    kwargs = dict(source_kwargs, batch_size=batch_size) if source in BATCHED else source_kwargs
    masks = PRODUCERS[source](index, todo, **kwargs)  # a generator starts at the first mask; `learned` checks its checkpoint now
    options = recorded_options(PRODUCERS[source], source_kwargs)
    earlier = (read_manifest(index.root, source) or {}).get("options", {}) if len(todo) < len(paths) else {}
    changed = sorted(k for k, v in earlier.items() if k not in RUNTIME_OPTIONS and options.get(k) != v)
    if changed:
        folder = manifest_path(index.root, source).parent
        was = ", ".join(f"{k}={earlier[k]!r} (now {options.get(k)!r})" for k in changed)
        if todo:
            raise DatasetError(
                manifest_path(index.root, source),
                f"{len(paths) - len(todo)} masks here were written with {was}; delete {folder} to recompute them, or use the same options",
            )
        log.warning("%s: all %d masks exist, written with %s: nothing recomputed (delete the folder to recompute them)", folder, len(paths), was)
        return 0
    for folder in sorted({p.parent for p in paths.values()}):
        remove_temporaries(folder)
    write_manifest(index.root, source, options)
    if not todo:
        return 0
    size = mask_size(index)
    written = 0
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, disable=not progress) as bar:
        task = bar.add_task(f"silhouettes/{source}", total=len(todo))
        for view, frame, mask in masks:
            if mask.shape != size:
                raise RuntimeError(f"source {source!r} produced a {mask.shape} mask, expected {size}")
            path = paths[(view, frame)]
            if not path.exists():  # never overwrite, even a file that appeared meanwhile
                write_mask_atomic(path, mask)
                written += 1
            bar.advance(task)
    return written
