"""``pvhdet evaluate-tracks pred=<tracks.csv> gt=<dataset root>``: MOT metrics of a tracks file
against a dataset's annotated identities (HOTA, MOTA, MOTP, IDF1, ID switches, MT/ML at 1 m).

The scored frames are ``frames=<file>`` (one frame number per line) or the annotated frames
from the first to the last frame of the tracks (frames without track lines count as frames with
no tracks)."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.commands.track import annotated_tracks, mot_table
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.errors import DatasetError
from pvhdet.metrics import read_frames
from pvhdet.tracking import frame_tracks, mot_metrics, read_tracks_csv


def main(cfg: DictConfig) -> dict[str, float]:
    index = load_index(cfg.gt, resolve_layout(cfg.gt, cfg.format))
    points = read_tracks_csv(cfg.pred)
    if cfg.get("frames"):
        frames = read_frames(cfg.frames)
        unannotated = sorted(set(frames) - set(index.annotation_paths))
        if unannotated:
            raise DatasetError(cfg.frames, f"frames {unannotated[:5]} have no annotation in {cfg.gt}")
    else:
        first, last = (min(p.frame for p in points), max(p.frame for p in points)) if points else (0, -1)
        frames = [f for f in sorted(index.annotation_paths) if first <= f <= last]
    scores = mot_metrics(annotated_tracks(index, frames), frame_tracks(points), frames, threshold_m=cfg.threshold_m)
    print(mot_table(scores))
    print(f"{len(frames)} frames scored, {int(scores['num_gt_ids'])} people, {int(scores['num_pred_ids'])} tracks")
    if cfg.get("json"):
        Path(cfg.json).write_text(json.dumps(scores, indent=2))
    return scores
