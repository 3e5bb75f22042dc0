"""How good a stored silhouette source is: its IoU with a reference source (e.g. the simulator's
``rendered`` masks) and how much of each annotated person's box it covers.

- **IoU** (:func:`iou_scores`): ``pooled`` is, per camera, the summed intersections over the
  summed unions of its frames, then the mean over the cameras; ``pooled_frames_2plus`` the same
  without each camera's first frame (an online background model cannot segment it);
  ``per_image`` the mean of the images' IoUs (images, and cameras, where both masks are always
  empty are left out).
- **Box coverage** (:func:`box_coverage`): per visible annotated person (a finite box), the share
  of its box's pixels (the box scaled to the mask size, :mod:`pvhdet.data.box_pixels`) that the
  mask marks as person; a person is *covered* when that share is at least ``min_cover``; and the
  share of the marked pixels that lie inside some annotated box (``in_boxes``: low for a source
  that marks much else, which the coverage alone would reward). Needs no reference masks, so it
  also measures a source on real annotated frames.

Masks are binarised as the occupancy does (``> threshold``, the threshold ``source.json``
records; 0.5 without one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pvhdet.data.box_pixels import box_slices, fill_boxes, scale_boxes
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.masks import mask_size, read_manifest, read_mask, silhouette_path
from pvhdet.errors import DatasetError

MIN_COVER = 0.3  # share of a box's pixels a mask must mark for its person to count as covered

Masks = dict[tuple[int, int], np.ndarray]  # (view, frame) -> bool H x W


def read_source_masks(index: DatasetIndex, source: str, frames: list[int] | None = None) -> Masks:
    """The ``source`` masks of every view of ``frames`` (default: all), binarised; a DatasetError
    naming the first missing file."""
    threshold = float((read_manifest(index.root, source) or {}).get("threshold", 0.5))
    size = mask_size(index)
    masks = {}
    for frame in index.frames if frames is None else frames:
        for view in range(index.layout.num_views):
            path = silhouette_path(index.root, index.layout, source, view, frame)
            if not path.is_file():
                raise DatasetError(path, f"'{source}' mask missing; run `pvhdet silhouettes source={source}` first")
            masks[(view, frame)] = read_mask(path, size) > threshold
    return masks


def iou_scores(predicted: Masks, truth: Masks, frames: list[int], views: int) -> dict:
    """The IoUs of the module docstring of ``predicted`` against ``truth`` over ``frames`` x ``views``."""
    per_camera, per_camera_late, per_image = [], [], []
    for view in range(views):
        inter = np.array([(predicted[(view, f)] & truth[(view, f)]).sum() for f in frames], float)
        union = np.array([(predicted[(view, f)] | truth[(view, f)]).sum() for f in frames], float)
        per_camera.append(inter.sum() / union.sum() if union.sum() else np.nan)
        per_camera_late.append(inter[1:].sum() / union[1:].sum() if union[1:].sum() else np.nan)
        per_image += [i / u for i, u in zip(inter, union) if u > 0]
    return {
        "iou_pooled": float(np.nanmean(per_camera)),
        "iou_pooled_frames_2plus": float(np.nanmean(per_camera_late)),
        "iou_per_image": float(np.mean(per_image)),
        "iou_pooled_per_camera": [float(x) for x in per_camera],
    }


@dataclass(frozen=True)
class Coverage:
    """Box coverage of one camera: ``people`` visible annotated boxes, their ``mean_share`` of
    box pixels marked person, the share ``covered`` with at least ``min_cover`` marked, and the
    share ``in_boxes`` of all its marked pixels that lie inside a box (NaN: none marked)."""

    people: int
    mean_share: float
    covered: float
    in_boxes: float


def box_coverage(index: DatasetIndex, masks: Masks, frames: list[int], min_cover: float = MIN_COVER) -> list[Coverage]:
    """Per camera, how much of the annotated people's boxes of ``frames`` the ``masks`` cover."""
    if not 0.0 < min_cover <= 1.0:
        raise ValueError(f"min_cover must be in (0, 1], got {min_cover}")
    size = mask_size(index)
    views = index.layout.num_views
    shares: list[list[float]] = [[] for _ in range(views)]
    marked, inside = np.zeros(views), np.zeros(views)
    for frame in frames:
        extents = scale_boxes(index.annotation(frame).boxes, index.layout.calibration_size, size)  # N x V x 4
        for view, per_view in enumerate(shares):
            mask = masks[(view, frame)]
            for extent in extents[:, view]:
                region = box_slices(extent, size)
                if region is not None:
                    per_view.append(float(mask[region].mean()))
            marked[view] += mask.sum()
            inside[view] += (mask & (fill_boxes(extents[:, view], size) > 0)).sum()
    nan = float("nan")
    return [
        Coverage(
            len(s),
            float(np.mean(s)) if s else nan,
            float(np.mean(np.array(s) >= min_cover)) if s else nan,
            float(inside[v] / marked[v]) if marked[v] else nan,
        )
        for v, s in enumerate(shares)
    ]


def quality_table(index: DatasetIndex, source: str, reference: str | None, min_cover: float = MIN_COVER) -> tuple[str, dict]:
    """A plain-text table, one row per camera, of ``source`` against ``reference`` masks (IoU,
    where those exist; None: none) and against the annotation boxes, and the numbers as a dict
    (``iou``: :func:`iou_scores` or None; ``people``, ``covered``: pooled over the cameras;
    ``in_boxes``: the cameras' mean)."""
    frames = list(index.frames)
    masks = read_source_masks(index, source, frames)
    views = index.layout.num_views
    has_reference = reference is not None and silhouette_path(index.root, index.layout, reference, 0, frames[0]).is_file()
    iou = iou_scores(masks, read_source_masks(index, reference, frames), frames, views) if has_reference else None
    coverage = box_coverage(index, masks, frames, min_cover)
    lines = [
        f"silhouettes '{source}' of {index.root}: {views} cameras x {len(frames)} frames"
        + (f", IoU against '{reference}'" if iou else f" (no '{reference}' masks: no IoU)" if reference else ""),
        f"{'camera':<10} {'IoU pooled':>10} {'people':>7} {'box share':>10} {f'covered >= {min_cover:g}':>14} {'in boxes':>9}",
    ]
    for view, (camera, c) in enumerate(zip(index.cameras, coverage)):
        iou_text = f"{iou['iou_pooled_per_camera'][view]:.3f}" if iou else "-"
        lines.append(f"{camera.name:<10} {iou_text:>10} {c.people:>7d} {c.mean_share:>10.3f} {c.covered:>14.1%} {c.in_boxes:>9.1%}")
    people = sum(c.people for c in coverage)
    covered = sum(c.covered * c.people for c in coverage if c.people) / max(people, 1)
    in_boxes = float(np.nanmean([c.in_boxes for c in coverage]))
    iou_text = f"{iou['iou_pooled']:.3f}" if iou else "-"
    lines.append(f"{'all':<10} {iou_text:>10} {people:>7d} {'':>10} {covered:>14.1%} {in_boxes:>9.1%}")
    return "\n".join(lines), {"iou": iou, "people": people, "covered": covered, "in_boxes": in_boxes}
