"""``pvhdet track``: tracking by detection on the ground plane.

``pvhdet track ckpt_path=<file.ckpt> [data=... data.root=...]`` predicts every frame of the data
and tracks the detections; ``pvhdet track detections=<detections.csv> [data=... data.root=...]``
tracks a file ``pvhdet predict`` wrote (its ``frames.txt`` beside it lists the frames without
detections). The tracker is the ``tracker`` config group (``tracker=kalman``). Frame times come
from the dataset layout's frame rate (``frame_rate=`` overrides it). Writes ``tracks.csv`` and
``tracks.json``; when the data has annotations (their personIDs are identities), prints the MOT
metrics at ``threshold_m`` (1 m) and writes ``track_metrics.json``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from pathlib import Path

import hydra
import numpy as np
from omegaconf import DictConfig

from pvhdet.commands.build import output_dir
from pvhdet.commands.predict import predict_frames
from pvhdet.data.formats import DatasetIndex, load_index, resolve_layout
from pvhdet.errors import ConfigError
from pvhdet.metrics import read_frames
from pvhdet.tracking import Detections, TrackPoint, frame_tracks, mot_metrics, read_detections, write_tracks_csv, write_tracks_json

log = logging.getLogger(__name__)
SHOWN = ("HOTA", "MOTA", "MOTP_m", "IDF1", "IDSW", "MT", "ML", "FP", "FN")


def annotated_tracks(index: DatasetIndex, frames: Iterable[int]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """The ground truth of ``frames`` as tracks: per frame (personIDs, N x 2 metres) of the
    annotated people on the positionID grid (those a detector can find)."""
    out = {}
    for frame in frames:
        ann = index.annotation(frame)
        inside = index.layout.grid.contains(ann.xy)
        out[frame] = (ann.person_id[inside], ann.xy[inside])
    return out


def mot_table(scores: dict[str, float]) -> str:
    """The MOT metrics people read, on one line (ratios in percent)."""
    cells = [f"{k} {100 * scores[k]:.1f}" if k in ("HOTA", "MOTA", "IDF1") else f"{k} {scores[k]:.3g}" for k in SHOWN]
    return "  ".join(cells)


def track_points(tracker_cfg: DictConfig, detections: list[Detections]) -> list[TrackPoint]:
    return hydra.utils.instantiate(tracker_cfg).track(detections)


def main(cfg: DictConfig) -> dict[str, float]:
    out = output_dir(cfg)
    if cfg.get("detections"):
        csv = Path(cfg.detections)
        index = load_index(cfg.data.root, resolve_layout(cfg.data.root, cfg.data.format)) if cfg.data.get("root") else None
        frames_file = csv.parent / "frames.txt"
        frames = read_frames(frames_file) if frames_file.is_file() else None
        if frames is None:
            log.warning("%s has no frames.txt beside it: frames without detections are not known and count as gaps in time", csv)
        rate = cfg.get("frame_rate") or (index.layout.frame_rate if index is not None else None)
        if not rate:
            raise ConfigError("the frame rate is unknown: give data=<...> data.root=<dataset> or frame_rate=<frame numbers per second>")
        detections = read_detections(csv, rate, frames)
    else:
        _, dm, rows = predict_frames(cfg)
        index = dm.load()
        rate = cfg.get("frame_rate") or index.layout.frame_rate
        if not rate:
            raise ConfigError(
                f"{index.root}: the frame rate is unknown: give frame_rate (frame numbers per second) in dataset.yaml or frame_rate=<...>"
            )
        detections = [Detections(r["frame"], r["frame"] / rate, r["xy"].double().numpy(), r["score"].double().numpy()) for r in rows]
    points = track_points(cfg.tracker, detections)
    out.mkdir(parents=True, exist_ok=True)
    frames = [d.frame for d in detections]
    write_tracks_csv(out / "tracks.csv", points)
    write_tracks_json(out / "tracks.json", points, frames)
    log.info("%d track points of %d tracks over %d frames written to %s", len(points), len({p.track_id for p in points}), len(frames), out)
    scored = [f for f in frames if index is not None and f in index.annotation_paths]
    if not scored:
        log.info("no annotated frames: tracks written, no MOT metrics")
        return {}
    scores = mot_metrics(annotated_tracks(index, scored), frame_tracks(points), scored, threshold_m=cfg.threshold_m)
    print(mot_table(scores))
    (out / "track_metrics.json").write_text(json.dumps(scores, indent=2))
    return scores
