"""Where a model's errors on a realistic MultiviewX-scene folder lie: how many false positives
sit on people the renderer saw but the annotations leave out, and how many near the area's edge.

    python experiments/results/transfer_multiviewx/error_sources.py <real_frames folder> <pvhdet test run dir> [out.json]

The folder's ``extra/matchings_1based/Camera*_3d.txt`` (Unity's export: every person each camera
sees, frame k + 1 for image k, the last three numbers the foot centre in metres) gives all the
people in view; the annotations hold only those inside the 25 x 16 m area (and not all of them).
The run dir is a ``pvhdet test ... data.split=all`` output (``test.txt``, ``gt.txt`` in grid
units of the MultiviewX layout, ``frames.txt``). Matching is the MODA's (0.5 m, the Hungarian method). A
diagnosis only: nothing here is fitted to the frames.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from pvhdet.data.formats import MULTIVIEWX
from pvhdet.metrics.moda import match_pairs
from pvhdet.metrics.result_files import read_frames, read_reference

THRESHOLD_M = 0.5  # MODA's match distance on MultiviewX
SAME_PERSON_M = 0.3  # an in-view person this close to an annotated one is that person
EDGE_M = 1.0  # "near the edge": this close to the area's border


def people_in_view(folder: Path) -> dict[int, np.ndarray]:
    """Image frame -> N x 2 ground positions (metres) of every person some camera sees."""
    seen: dict[int, dict[int, tuple[float, float]]] = defaultdict(dict)
    files = sorted((folder / "extra" / "matchings_1based").glob("Camera*_3d.txt"))
    if not files:
        raise FileNotFoundError(f"{folder}/extra/matchings_1based: no Camera*_3d.txt")
    for path in files:
        for line in path.read_text().splitlines():
            v = line.split()
            seen[int(v[0]) - 1][int(v[1])] = (float(v[-3]), float(v[-2]))
    return {frame: np.array(list(people.values())) for frame, people in seen.items()}


def unmatched(a: np.ndarray, b: np.ndarray, threshold: float) -> np.ndarray:
    """Indices of the rows of ``a`` that the matching to ``b`` leaves alone."""
    _, matched, _ = match_pairs(a, b, threshold)
    return np.setdiff1d(np.arange(len(a)), matched)


def edge_distance(xy: np.ndarray) -> np.ndarray:
    """Distance (metres) of each ground point to the border of the layout's area."""
    x0, x1, y0, y1 = MULTIVIEWX.grid.extent
    return np.minimum.reduce([xy[:, 0] - x0, x1 - xy[:, 0], xy[:, 1] - y0, y1 - xy[:, 1]])


def error_sources(folder: Path, run: Path) -> dict:
    grid, none = MULTIVIEWX.grid, np.zeros((0, 2))
    det, gt = read_reference(run / "test.txt"), read_reference(run / "gt.txt")
    everyone = people_in_view(folder)
    n = defaultdict(int)
    for frame in read_frames(run / "frames.txt"):
        D, G = grid.world_from_cell(det.get(frame, none)), grid.world_from_cell(gt.get(frame, none))
        fp, fn = unmatched(D, G, THRESHOLD_M), unmatched(G, D, THRESHOLD_M)
        left_out = everyone.get(frame, none)
        left_out = left_out[unmatched(left_out, G, SAME_PERSON_M)]  # in view, not annotated
        n["frames"] += 1
        n["annotated"] += len(G)
        n["detections"] += len(D)
        n["fp"] += len(fp)
        n["fn"] += len(fn)
        n["in_view_not_annotated"] += len(left_out)
        n["fp_on_a_person_not_annotated"] += len(D[fp]) - len(unmatched(D[fp], left_out, THRESHOLD_M))
        n[f"fp_within_{EDGE_M:g}m_of_the_edge"] += int((edge_distance(D[fp]) < EDGE_M).sum())
        n[f"fn_within_{EDGE_M:g}m_of_the_edge"] += int((edge_distance(G[fn]) < EDGE_M).sum())
    out = dict(n)
    out["moda"] = 100.0 * (1 - (n["fp"] + n["fn"]) / n["annotated"])
    out["moda_without_those_fp"] = 100.0 * (1 - (n["fp"] - n["fp_on_a_person_not_annotated"] + n["fn"]) / n["annotated"])
    return out


if __name__ == "__main__":
    result = error_sources(Path(sys.argv[1]), Path(sys.argv[2]))
    print(json.dumps(result, indent=1))
    if len(sys.argv) > 3:
        Path(sys.argv[3]).write_text(json.dumps(result, indent=1) + "\n")
