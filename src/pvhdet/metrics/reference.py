"""Result files in the community's reference format, and their evaluation with :class:`MODA`.

Format (MVDet's ``gt.txt`` / ``test.txt``, read by its CLEAR_MOD tools): plain text, one detection
per line, ``frame x y`` separated by whitespace, where x, y are the (ix, iy) node indices of the
annotation grid (2.5 cm positionID grid: ``positionID = ix + nx * iy``). MVDet writes integers.
A frame without detections has no line, so the format cannot list an empty frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pvhdet.errors import DatasetError
from pvhdet.geometry import WorldGrid
from pvhdet.metrics.moda import MODA


def write_reference(path: Path | str, frames: Sequence[int], xys: Sequence[np.ndarray], grid: WorldGrid) -> None:
    """Write ``xys[i]`` (N x 2 world metres) of frame ``frames[i]`` as ``frame ix iy`` lines.

    ``grid`` is the annotation (positionID) grid; positions are rounded to its nearest node, not
    clipped onto it, and written as integers like MVDet.
    """
    if len(frames) != len(xys):
        raise ValueError(f"got {len(frames)} frames but {len(xys)} position arrays")
    lines = []
    for frame, xy in zip(frames, xys):
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2 or xy.shape[1] != 2 or not np.isfinite(xy).all():
            raise ValueError(f"positions of frame {frame} must be finite N x 2 metres, got shape {xy.shape}")
        ij = np.rint(grid.cell_from_world(xy)).astype(np.int64)  # N x 2 (ix, iy)
        lines += [f"{int(frame)} {ix} {iy}\n" for ix, iy in ij]
    Path(path).write_text("".join(lines))


def read_reference(path: Path | str) -> dict[int, np.ndarray]:
    """Read a ``frame x y`` file -> {frame: N x 2 float64 positions in grid units}.

    Blank lines are ignored. Raises DatasetError (a ValueError) naming the file and line for a line that is not
    three numbers, a non-integer frame, or a non-finite position.
    """
    path = Path(path)
    points: dict[int, list[tuple[float, float]]] = {}
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(path, f"cannot read result file ({exc.__class__.__name__}: {exc})") from None
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        try:
            if len(fields) != 3:
                raise ValueError(f"expected 3 fields 'frame x y', got {len(fields)}")
            frame, x, y = (float(field) for field in fields)
            if not frame.is_integer():
                raise ValueError(f"frame {fields[0]} is not an integer")
            if not (np.isfinite(x) and np.isfinite(y)):
                raise ValueError("position is not finite")
        except ValueError as err:
            raise DatasetError(path, f"line {number}: {err}: {line.strip()!r}") from None
        points.setdefault(int(frame), []).append((x, y))
    return {frame: np.asarray(xy, dtype=np.float64) for frame, xy in points.items()}


def evaluate_files(
    pred_path: Path | str,
    gt_path: Path | str,
    cell: float = 0.025,
    threshold_m: float = 0.5,
    mvdet_compat: bool = False,
) -> dict[str, float]:
    """MODA, MODP, precision, recall (percent) and tp, fp, fn, n_gt of a result file against gt.

    The frames of the ground-truth file are the evaluated frames (a gt frame missing from the
    predictions has no detections). A prediction frame absent from the ground truth raises
    ValueError: the files do not belong together (another split, other frame numbering), since the
    format cannot say that a gt frame is empty. Matching runs in grid units with the threshold
    ``threshold_m / cell`` (20 for 0.5 m at 2.5 cm), as the reference tools do, so pairs exactly
    at the threshold are decided on exact integers. ``mvdet_compat`` as in :class:`MODA`.
    """
    preds, gts = read_reference(pred_path), read_reference(gt_path)
    extra = sorted(set(preds) - set(gts))
    if extra:
        raise DatasetError(pred_path, f"frames {extra[:5]}{'...' if len(extra) > 5 else ''} are not in {gt_path}")
    frames = sorted(gts)
    empty = np.zeros((0, 2))
    metric = MODA(threshold_m=threshold_m / cell, mvdet_compat=mvdet_compat)
    metric.update([preds.get(frame, empty) for frame in frames], [gts[frame] for frame in frames], frame_ids=frames)
    return {name: value.item() for name, value in metric.compute().items()}
