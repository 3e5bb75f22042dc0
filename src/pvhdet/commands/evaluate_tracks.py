"""``pvhdet evaluate-tracks pred=<tracks.csv> gt=<dataset root | tracks.csv>``: MOT metrics of a
tracks file against true identities (HOTA, MOTA, MOTP, IDF1, ID switches, MT/ML at 1 m).

The truth is a dataset's annotations (their personIDs; only the dataset's annotations are read)
or a ``tracks.csv`` of the true tracks (its track ids are the identities; no dataset at all).
The scored frames are ``frames=<file>`` (one frame number per line) or the truth's frames from
the first to the last frame of the tracks (frames without track lines count as frames with no
tracks; for a truth file, frames without its lines as frames without people)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.commands.track import annotated_tracks, mot_table
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.errors import DatasetError
from pvhdet.metrics import read_frames
from pvhdet.tracking import frame_tracks, mot_metrics, read_tracks_csv
from pvhdet.tracking.metrics import FrameTracks


def ground_truth(gt: Path, fmt: str) -> tuple[list[int], Callable[[list[int]], dict[int, FrameTracks]]]:
    """(the frames the truth covers, ``frames -> {frame: (ids, N x 2 metres)}``) of ``gt``: a
    true ``tracks.csv``, or a dataset root in layout ``fmt`` (only its annotations are read)."""
    if gt.is_file():
        truth = frame_tracks(read_tracks_csv(gt))
        return sorted(truth), lambda frames: {f: truth[f] for f in frames if f in truth}
    index = load_index(gt, resolve_layout(gt, fmt))
    return sorted(index.annotation_paths), lambda frames: annotated_tracks([index], frames)


def main(cfg: DictConfig) -> dict[str, float]:
    gt = Path(cfg.gt)
    known, truth_of = ground_truth(gt, cfg.format)
    points = read_tracks_csv(cfg.pred)
    if cfg.get("frames"):
        frames = read_frames(cfg.frames)
        unknown = sorted(set(frames) - set(known))
        if unknown and not gt.is_file():
            raise DatasetError(cfg.frames, f"frames {unknown[:5]} have no annotation in {cfg.gt}")
    else:
        first, last = (min(p.frame for p in points), max(p.frame for p in points)) if points else (0, -1)
        frames = [f for f in known if first <= f <= last]
    scores = mot_metrics(truth_of(frames), frame_tracks(points), frames, threshold_m=cfg.threshold_m)
    print(mot_table(scores))
    print(f"{len(frames)} frames scored, {int(scores['num_gt_ids'])} people, {int(scores['num_pred_ids'])} tracks")
    if cfg.get("json"):
        Path(cfg.json).write_text(json.dumps(scores, indent=2))
    return scores
