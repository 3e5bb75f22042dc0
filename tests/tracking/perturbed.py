"""Wildtrack's real annotations perturbed like a detector: the tracking case of issue 25.

All 400 annotated frames (0, 5, ..., 1995; 0.1 s per frame number, so 0.5 s apart), 313 people.
Per frame: 10 % of the annotated people dropped, 10 cm Gaussian noise per coordinate on the
rest, one false positive uniform on the positionID grid (x in [-3, 9), y in [-9, 27) m); every
detection scores 1. The identities (personIDs) stay with the ground truth: the trackers see
positions and scores only.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pvhdet.data.detections import write_detections
from pvhdet.data.formats import WILDTRACK, load_index
from pvhdet.metrics import write_frames
from pvhdet.tracking import Detections

GOAL_SEEDS = (0, 1, 2)  # the noise seeds the goal floors are asserted on


def wildtrack_truth(root: Path) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """{frame: (personIDs (N,), N x 2 world metres)} of every annotated Wildtrack frame."""
    index = load_index(root, WILDTRACK)
    annotations = {f: index.annotation(f) for f in index.frames}
    return {f: (a.person_id, a.xy) for f, a in annotations.items()}


def perturbed_like_a_detector(
    truth: dict[int, tuple[np.ndarray, np.ndarray]], seed: int, drop: float = 0.1, noise_m: float = 0.1, false_per_frame: int = 1
) -> list[Detections]:
    """The detections of the module docstring, one :class:`Detections` per frame of ``truth``."""
    return perturbed_with_identities(truth, seed, drop, noise_m, false_per_frame)[0]


def perturbed_with_identities(
    truth: dict[int, tuple[np.ndarray, np.ndarray]], seed: int, drop: float = 0.1, noise_m: float = 0.1, false_per_frame: int = 1
) -> tuple[list[Detections], list[np.ndarray]]:
    """:func:`perturbed_like_a_detector`'s detections and, per frame, whose each detection is (the
    personID, -1 for a false positive): for diagnostics (tests/tracking/errors.py), never for a tracker."""
    rng = np.random.default_rng(seed)
    detections, identities = [], []
    for f in sorted(truth):
        person_id, xy = truth[f]
        kept = rng.random(len(xy)) >= drop
        noisy = xy[kept] + rng.normal(0.0, noise_m, xy[kept].shape)
        false_positives = rng.uniform((-3.0, -9.0), (9.0, 27.0), (false_per_frame, 2))
        xy = np.concatenate([noisy, false_positives])
        detections.append(Detections(f, WILDTRACK.time_of(f), xy, np.ones(len(xy))))
        identities.append(np.concatenate([person_id[kept], np.full(false_per_frame, -1)]).astype(np.int64))
    return detections, identities


def main(argv: list[str]) -> None:
    """``python -m tests.tracking.perturbed <wildtrack root> <seed> <out dir>``: write the case as
    ``pvhdet track`` reads it (detections.csv, frames.txt, frame_rate.txt)."""
    root, seed, out = Path(argv[0]), int(argv[1]), Path(argv[2])
    detections = perturbed_like_a_detector(wildtrack_truth(root), seed)
    write_detections(
        out, [d.frame for d in detections], [d.xy for d in detections], [d.scores for d in detections], WILDTRACK.grid, WILDTRACK.frame_rate
    )
    write_frames(out / "frames.txt", [d.frame for d in detections])


if __name__ == "__main__":
    main(sys.argv[1:])
