"""``pvhdet track``: tracking by detection on the ground plane.

``pvhdet track detections=<detections.csv> [frame_rate=<n>]`` tracks a file ``pvhdet predict``
(or ``test``, ``video``) wrote; its ``frames.txt`` beside it lists the frames without detections
and its ``frame_rate.txt`` the frame rate. No dataset is read unless the command line names one
(``data=<...>`` and/or ``data.root=<dir>``): then its annotated identities score the tracks.
``pvhdet track ckpt_path=<file.ckpt> [data=... data.root=...]`` predicts every frame of the data
first, then tracks and scores.

Frame times come from the first known of ``frame_rate=``, the rate stored beside the file and
the dataset layout's (:class:`pvhdet.data.formats.FrameClock`). The tracker is the ``tracker``
config group (``tracker=offline``, the default here: every frame is known at once; ``tracker=online``
as ``pvhdet video`` runs it). Writes ``tracks.csv`` and ``tracks.json``; with annotations, prints
the MOT metrics at ``threshold_m`` (1 m) and writes ``track_metrics.json``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pvhdet.commands.build import output_dir
from pvhdet.commands.predict import predict_frames
from pvhdet.data.detections import read_detections, stored_frame_rate
from pvhdet.data.folders import one_folder
from pvhdet.data.formats import DatasetIndex, FrameClock, load_index, resolve_layout
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.metrics import read_frames
from pvhdet.tracking import Detections, TrackPoint, frame_tracks, mot_metrics, write_tracks_csv, write_tracks_json

log = logging.getLogger(__name__)
SHOWN = ("HOTA", "MOTA", "MOTP_m", "IDF1", "IDSW", "MT", "ML", "FP", "FN")
FRAME_RATE_HINT = "give frame_rate=<frame numbers per second> (or name a dataset whose layout knows it: data=<...> data.root=<dir>)"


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


def names_a_dataset(overrides: Iterable[str]) -> bool:
    """Whether command-line ``overrides`` choose a dataset (``data=...``, ``data.root=...`` or any
    other ``data.`` key, with or without ``+``/``++``); ``data.root=null`` chooses none."""
    keys = [o.lstrip("+~").split("=", 1) for o in overrides]
    named = [k for k in keys if k[0] == "data" or k[0].startswith("data.")]
    return bool(named) and not any(k[0] == "data.root" and len(k) == 2 and k[1] in ("null", "") for k in named)


def named_dataset(cfg: DictConfig) -> DatasetIndex | None:
    """The dataset the command line names (see :func:`names_a_dataset`), else None."""
    overrides = HydraConfig.get().overrides.task if HydraConfig.initialized() else []
    if not names_a_dataset(overrides):
        return None
    if OmegaConf.is_missing(cfg.data, "root") or not cfg.data.root:
        raise ConfigError("the command line names a dataset but not its folder: add data.root=<dir> (or name none to track without scoring)")
    root = one_folder(cfg.data.root)
    return load_index(root, resolve_layout(root, cfg.data.format))


def file_detections(csv: Path | str, frame_rate: float | None, layout_rate: float | None) -> list[Detections]:
    """The frames of a ``detections.csv`` (the empty ones its ``frames.txt`` lists included) on
    their clock: the first known of ``frame_rate`` (the command's), the rate stored beside the
    file and ``layout_rate`` (a named dataset's)."""
    csv = Path(csv)
    if not csv.is_file():
        raise DatasetError(csv, "no such detections file")
    frames_file = csv.parent / "frames.txt"
    frames = read_frames(frames_file) if frames_file.is_file() else None
    if frames is None:
        log.warning("%s has no frames.txt beside it: frames without detections are not known and count as gaps in time", csv)
    clock = FrameClock.first_known(frame_rate, stored_frame_rate(csv), layout_rate, source=csv, hint=FRAME_RATE_HINT)
    return [Detections(d.frame, clock.time_of(d.frame), d.xy, d.scores) for d in read_detections(csv, frames)]


def predicted_detections(cfg: DictConfig) -> tuple[DatasetIndex, list[Detections]]:
    """The checkpoint's detections on every frame of the data, on the data's clock."""
    _, dm, rows = predict_frames(cfg)
    index = dm.load()
    clock = FrameClock.first_known(cfg.get("frame_rate"), index.layout.frame_rate, source=index.root, hint=FRAME_RATE_HINT)
    return index, [Detections(r["frame"], clock.time_of(r["frame"]), r["xy"].double().numpy(), r["score"].double().numpy()) for r in rows]


def track_points(tracker_cfg: DictConfig, detections: list[Detections]) -> list[TrackPoint]:
    return hydra.utils.instantiate(tracker_cfg).track(detections)


def main(cfg: DictConfig) -> dict[str, float]:
    out = output_dir(cfg)
    if cfg.get("detections"):
        index = named_dataset(cfg)
        detections = file_detections(cfg.detections, cfg.get("frame_rate"), index.layout.frame_rate if index is not None else None)
    else:
        index, detections = predicted_detections(cfg)
    points = track_points(cfg.tracker, detections)
    out.mkdir(parents=True, exist_ok=True)
    frames = [d.frame for d in detections]
    write_tracks_csv(out / "tracks.csv", points)
    write_tracks_json(out / "tracks.json", points, frames)
    log.info("%d track points of %d tracks over %d frames written to %s", len(points), len({p.track_id for p in points}), len(frames), out)
    scored = [f for f in frames if index is not None and f in index.annotation_paths]
    if not scored:
        log.info("no annotated frames (no dataset named): tracks written, no MOT metrics")
        return {}
    scores = mot_metrics(annotated_tracks(index, scored), frame_tracks(points), scored, threshold_m=cfg.threshold_m)
    print(mot_table(scores))
    (out / "track_metrics.json").write_text(json.dumps(scores, indent=2))
    return scores
