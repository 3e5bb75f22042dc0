"""``pvhdet track``: tracking by detection on the ground plane.

``pvhdet track detections=<detections.csv> [frame_rate=<n>]`` tracks a file ``pvhdet predict``
(or ``test``, ``video``) wrote; its ``frames.txt`` beside it lists the frames without detections
and its ``frame_rate.txt`` the frame rate. No dataset is read unless the command line names one
(``data=<...>`` and/or ``data.root=<dir>``): then its annotated identities score the tracks.
``pvhdet track ckpt_path=<file.ckpt> [data=... data.root=...]`` predicts every frame of the data
first, then tracks and scores.

Frame times come from the first known of ``frame_rate=``, the rate stored beside the file and
the dataset layout's (:class:`pvhdet.data.formats.FrameClock`). Data of several folders (a list
``data.root``, or test scenes such as ``data=synthetic_multiviewx_scenes``; frame ids as in
:mod:`pvhdet.frame_ids`) is tracked one folder at a time (:meth:`Tracker.track_each`) and scored
over all of them, one folder's people distinct from another's. The tracker is the ``tracker``
config group (``tracker=offline``, the default here: every frame is known at once; ``tracker=online``
as ``pvhdet video`` runs it). Writes ``tracks.csv`` and ``tracks.json``; with annotations, prints
the MOT metrics at ``threshold_m`` (1 m) and writes ``track_metrics.json``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable, Sequence
from itertools import groupby
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from pvhdet.commands.build import build_datamodule, output_dir
from pvhdet.commands.predict import predict_frames
from pvhdet.data.detections import read_detections, stored_frame_rate
from pvhdet.data.formats import DatasetIndex, FrameClock
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.frame_ids import split_frame_id
from pvhdet.metrics import read_frames
from pvhdet.tracking import Detections, frame_tracks, mot_metrics, write_tracks_csv, write_tracks_json

log = logging.getLogger(__name__)
SHOWN = ("HOTA", "MOTA", "MOTP_m", "IDF1", "IDSW", "MT", "ML", "FP", "FN")
FRAME_RATE_HINT = "give frame_rate=<frame numbers per second> (or name a dataset whose layout knows it: data=<...> data.root=<dir>)"
PERSON_STRIDE = 2**32  # with several folders, folder k's personIDs are offset by k * PERSON_STRIDE


def folder_of(frame: int, indexes: Sequence[DatasetIndex]) -> tuple[int, int]:
    """(folder, frame number) of a frame of the data ``indexes`` (one index per folder): the
    frame id's folder with several folders, else (0, frame) (:func:`pvhdet.frame_ids.split_frame_id`)."""
    folder, number = split_frame_id(frame, len(indexes))
    if folder >= len(indexes):
        raise ConfigError(f"frame id {frame} is frame {number} of folder {folder}, but the named data has {len(indexes)} folders")
    return folder, number


def is_annotated(frame: int, indexes: Sequence[DatasetIndex]) -> bool:
    folder, number = folder_of(frame, indexes)
    return number in indexes[folder].annotation_paths


def annotated_tracks(indexes: Sequence[DatasetIndex], frames: Iterable[int]) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """The ground truth of ``frames`` as tracks: per frame (personIDs, N x 2 metres) of the
    annotated people on the positionID grid (those a detector can find). ``indexes`` are the
    data's folders; with several, folder k's personIDs are offset by ``k * PERSON_STRIDE``, so
    that one personID in two folders (two test scenes) is two people."""
    out = {}
    for frame in frames:
        k, number = folder_of(frame, indexes)
        ann = indexes[k].annotation(number)
        inside = indexes[k].layout.grid.contains(ann.xy)
        out[frame] = (ann.person_id[inside].astype(np.int64) + k * PERSON_STRIDE, ann.xy[inside])
    return out


def folder_sequences(detections: list[Detections], indexes: Sequence[DatasetIndex] | None) -> list[list[Detections]]:
    """The frames as sequences to track: one per folder of the data (:func:`folder_of`, in frame
    order; so one for data of one folder), or all of them as one when no data is named."""
    if indexes is None:
        return [detections]
    return [list(group) for _, group in groupby(detections, key=lambda d: folder_of(d.frame, indexes)[0])]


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


def named_dataset(cfg: DictConfig) -> list[DatasetIndex] | None:
    """The folders (one index each) of the dataset the command line names (see
    :func:`names_a_dataset`; synthetic data is rendered if missing, as ``fit`` would), else None."""
    overrides = HydraConfig.get().overrides.task if HydraConfig.initialized() else []
    if not names_a_dataset(overrides):
        return None
    if OmegaConf.is_missing(cfg.data, "root") or not cfg.data.root:
        raise ConfigError("the command line names a dataset but not its folder: add data.root=<dir> (or name none to track without scoring)")
    return build_datamodule(cfg).indexes()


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


def predicted_detections(cfg: DictConfig) -> tuple[list[DatasetIndex], list[Detections]]:
    """The data's folders and the checkpoint's detections on every frame of it, on the data's clock."""
    _, dm, rows = predict_frames(cfg)
    indexes = dm.indexes()
    clock = FrameClock.first_known(cfg.get("frame_rate"), indexes[0].layout.frame_rate, source=indexes[0].root, hint=FRAME_RATE_HINT)
    return indexes, [Detections(r["frame"], clock.time_of(r["frame"]), r["xy"].double().numpy(), r["score"].double().numpy()) for r in rows]


def main(cfg: DictConfig) -> dict[str, float]:
    out = output_dir(cfg)
    if cfg.get("detections"):
        indexes = named_dataset(cfg)
        detections = file_detections(cfg.detections, cfg.get("frame_rate"), indexes[0].layout.frame_rate if indexes else None)
    else:
        indexes, detections = predicted_detections(cfg)
    points = hydra.utils.instantiate(cfg.tracker).track_each(folder_sequences(detections, indexes))
    out.mkdir(parents=True, exist_ok=True)
    frames = [d.frame for d in detections]
    write_tracks_csv(out / "tracks.csv", points)
    write_tracks_json(out / "tracks.json", points, frames)
    log.info("%d track points of %d tracks over %d frames written to %s", len(points), len({p.track_id for p in points}), len(frames), out)
    scored = [f for f in frames if indexes and is_annotated(f, indexes)]
    if not scored:
        log.info("no annotated frames (no dataset named): tracks written, no MOT metrics")
        return {}
    scores = mot_metrics(annotated_tracks(indexes, scored), frame_tracks(points), scored, threshold_m=cfg.threshold_m)
    print(mot_table(scores))
    (out / "track_metrics.json").write_text(json.dumps(scores, indent=2))
    return scores
