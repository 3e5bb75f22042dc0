"""Write a synthetic dataset in the public Wildtrack / MultiviewX on-disk layout.

::

    <out>/synth.json                                  generator parameters (written first; the domain
                                                      randomization switches when any is on)
    <out>/dataset.yaml                                the rig's Layout (Layout.to_yaml)
    <out>/calibrations/...                            packaged rigs without distortion: their XMLs, byte for
                                                      byte; other rigs: written (zero distortion, see rigs)
    <out>/Image_subsets/C<v>/<frame>.png              images at image_scale of the calibration size
    <out>/silhouettes/rendered/C<v>/<frame>.png       255 where a person is visible
    <out>/annotations_positions/<frame>.json          boxes in calibration pixels (written last)
    <out>/synth.done                                  the parameters again, once every frame is written

Every file is written to a temporary name in its folder and renamed into place, so it is either
complete or absent. A frame is complete once its annotation file exists: a rerun with the same
parameters skips complete frames (resume after a kill) and redraws the others with identical
bytes (every frame is a pure function of the parameters and its frame number). One process
writes a dataset folder at a time (an exclusive lock on ``.<out name>.lock`` beside it; others
wait for it); readers that must not write (the other ranks of a distributed run) wait for
``synth.done`` with :func:`wait_for_synthesis`.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import shutil
import time
from collections.abc import Mapping
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from pvhdet.atomic import TMP_SUFFIX, atomic_path, exclusive_lock, remove_temporaries, write_bytes_atomic
from pvhdet.data.formats import Layout, write_annotation, write_camera
from pvhdet.data.masks import silhouette_path, write_manifest, write_mask_atomic
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.resources import resource_path
from pvhdet.simulator.frames import FrameRenderer, RenderedFrame
from pvhdet.simulator.randomization import DomainRandomization
from pvhdet.simulator.rigs import Rig, load_rig
from pvhdet.simulator.scene import build_scene

# The generator's name in synth.json, not a module path: it keeps the value it had when the
# simulator was pvhdet.data.synthetic, so datasets already on disk keep matching their parameters.
GENERATOR = "pvhdet.data.synthetic"
FORMAT_VERSION = 1
MARKER = "synth.json"
DONE = "synth.done"
SILHOUETTE_SOURCE = "rendered"
OWNED = ("Image_subsets", "annotations_positions", "calibrations", "silhouettes/rendered", "dataset.yaml", MARKER, DONE)


def image_size_for(calibration_size: tuple[int, int], image_scale: float) -> tuple[int, int]:
    """(H, W) of images stored at ``image_scale`` of ``calibration_size``, at least 1 x 1."""
    H, W = calibration_size
    return max(1, round(H * image_scale)), max(1, round(W * image_scale))


def ground_texel(image_scale: float) -> float:
    """Paving texture resolution (metres per texel) fine enough for ``image_scale``."""
    return min(max(0.005 / image_scale, 0.01), 0.05)


def synth_params(
    rig: Rig, frames: int | None, image_scale: float, seed: int, num_people: int | None, ring_cameras: int, randomize: DomainRandomization
) -> dict:
    """The validated, defaults-resolved parameters that determine every output byte. Without
    randomization they are what they were before randomization existed (no ``randomize`` key), so
    datasets rendered then still match; with it, every switch is recorded."""
    if frames is None:
        frames = rig.default_frames
    if int(frames) != frames or frames < 1:
        raise ConfigError(f"frames must be a positive integer, got {frames!r}")
    annotated = rig.annotated_people(num_people)
    if annotated and rig.max_frames is not None and frames > rig.max_frames:
        raise ConfigError(f"frames={frames}: the {rig.name} rig has {rig.max_frames} annotated frames")
    if not (isinstance(image_scale, (int, float)) and 0 < image_scale <= 1):
        raise ConfigError(f"image_scale must be in (0, 1], got {image_scale!r}")
    if int(seed) != seed or seed < 0:
        raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
    if not annotated:
        num_people = rig.default_people if num_people is None else num_people
        if int(num_people) != num_people or num_people < 1:
            raise ConfigError(f"num_people must be a positive integer, got {num_people!r}")
    params = {
        "generator": GENERATOR,
        "version": FORMAT_VERSION,
        "rig": rig.key,
        "frames": int(frames),
        "image_scale": float(image_scale),
        "seed": int(seed),
        "num_people": None if num_people is None else int(num_people),
        "ring_cameras": rig.layout.num_views if rig.key == "ring" or rig.key.startswith("random:") else None,
        "image_size": list(image_size_for(rig.layout.calibration_size, image_scale)),
    }
    if randomize.any:
        params["randomize"] = randomize.to_dict()
    return params


# --------------------------------------------------------------------------------------------
# Files


def _encode_png(image) -> bytes:
    ok, png = cv2.imencode(".png", image)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return png.tobytes()


def _read_marker(path: Path) -> dict | None:
    """The parameters in a ``synth.json`` written by this generator, else None."""
    try:
        spec = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return spec if isinstance(spec, dict) and spec.get("generator") == GENERATOR else None


def _params_bytes(params: dict) -> bytes:
    return (json.dumps(params, indent=1, sort_keys=True) + "\n").encode()


def is_complete(out: Path, params: dict) -> bool:
    """Whether ``out`` holds every frame of a dataset written with ``params``."""
    done = out / DONE
    return done.is_file() and done.read_bytes() == _params_bytes(params)


def _remove_owned(out: Path) -> None:
    """Delete the files and folders this generator writes (and nothing else) under ``out``."""
    for name in OWNED:
        p = out / name
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        elif p.exists() or p.is_symlink():
            p.unlink()


def _remove_stale_temporaries(out: Path) -> None:
    """Delete temporary files and staging folders left by a killed run in the owned folders."""
    for name in OWNED:
        remove_temporaries(out / name, recursive=True)
    for p in out.glob(f".*{TMP_SUFFIX}"):
        if p.is_dir():
            shutil.rmtree(p)
        elif p.is_file():
            p.unlink()


def prepare_output(out: Path, params: dict, overwrite: bool) -> None:
    """Make ``out`` ready for ``params`` and write its ``synth.json``.

    Raises DatasetError when ``out`` is not a folder, or holds something else (a non-synthetic
    dataset, or a synthetic one with other parameters), unless ``overwrite``: then the
    generator's own folders and files in ``out`` (``OWNED``) are deleted first.
    """
    if out.exists() and not out.is_dir():
        raise DatasetError(out, "exists and is not a folder")
    marker = out / MARKER
    if out.is_dir() and any(out.iterdir()):
        existing = _read_marker(marker)
        if existing is None:
            if not overwrite:
                raise DatasetError(
                    out,
                    f"is not empty and is not a pvhdet synthetic dataset (no valid {MARKER}); "
                    "choose another folder, or pass overwrite=True to replace its dataset folders",
                )
            _remove_owned(out)
        elif existing != params:
            if not overwrite:
                raise DatasetError(
                    marker,
                    f"was written with different parameters ({_difference(existing, params)}); use another folder, the same parameters, or overwrite=True",
                )
            _remove_owned(out)
    out.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(out)
    write_bytes_atomic(marker, _params_bytes(params))


def _difference(old: dict, new: dict, shown: int = 6) -> str:
    """``key: old -> new`` for the parameters that differ (nested ones as ``key.sub``; the first ``shown``)."""

    def flat(d: dict) -> dict:
        out = {}
        for k, v in d.items():
            out.update({f"{k}.{s}": w for s, w in v.items()} if isinstance(v, dict) else {k: v})
        return out

    a, b = flat(old), flat(new)
    keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    more = f", and {len(keys) - shown} more" if len(keys) > shown else ""
    return ", ".join(f"{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in keys[:shown]) + more


def write_static_files(out: Path, rig: Rig) -> None:
    """Calibrations and ``dataset.yaml``. The images are pinhole renders, so the calibrations have
    no distortion: packaged ones without distortion are copied byte for byte, every other rig's
    cameras are written with ``write_camera`` without their distortion (same K, R, t)."""
    calib = out / "calibrations"
    if rig.calibration_resource is not None and not any(c.distorted for c in rig.cameras):
        src = resource_path(rig.calibration_resource, "calibrations")
        for f in sorted(src.rglob("*.xml")):
            write_bytes_atomic(calib / f.relative_to(src), f.read_bytes())
    else:
        staging = out / f".calibrations.{os.getpid()}{TMP_SUFFIX}"
        if staging.exists():
            shutil.rmtree(staging)
        for cam in rig.cameras:
            write_camera(staging, rig.layout, cam.undistorted())
        for f in sorted((staging / "calibrations").rglob("*.xml")):
            target = calib / f.relative_to(staging / "calibrations")
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(f, target)
        shutil.rmtree(staging)
    with atomic_path(out / "dataset.yaml") as tmp:
        rig.layout.to_yaml(tmp)


def annotation_path(out: Path, layout: Layout, frame: int) -> Path:
    return out / "annotations_positions" / layout.annotation_name(frame)


def write_frame(out: Path, layout: Layout, rendered: RenderedFrame) -> None:
    """Images and masks of every view, then (last) the annotation that marks the frame complete."""
    frame = rendered.annotation.frame
    for v, (image, mask) in enumerate(zip(rendered.images, rendered.masks)):
        write_bytes_atomic(out / "Image_subsets" / layout.image_dirs[v] / layout.image_name(frame), _encode_png(image))
        write_mask_atomic(silhouette_path(out, layout, SILHOUETTE_SOURCE, v, frame), mask, durable=False)  # a rerun redraws it
    with atomic_path(annotation_path(out, layout, frame)) as tmp:
        write_annotation(tmp, rendered.annotation)


# --------------------------------------------------------------------------------------------
# Driver

_WORKER: tuple[FrameRenderer, Path, Layout] | None = None
_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextmanager
def _single_threaded_children():
    """Children started inside get one BLAS/OpenMP thread each (the pool is the parallelism;
    idle BLAS threads spinning on the same cores halve the speed). The parent's environment is
    restored afterwards."""
    saved = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update(dict.fromkeys(_THREAD_VARS, "1"))
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _init_worker(renderer: FrameRenderer, out: Path, layout: Layout) -> None:
    global _WORKER
    cv2.setNumThreads(1)
    _WORKER = (renderer, out, layout)


def _render_and_write(k: int) -> int:
    renderer, out, layout = _WORKER
    write_frame(out, layout, renderer.render(k))
    return k


PARAMETERS = ("rig", "frames", "image_scale", "seed", "num_people", "ring_cameras", "random_area", "randomize")  # what fixes the bytes


def _rig_and_params(
    rig: str,
    frames: int | None = None,
    image_scale: float = 0.25,
    seed: int = 0,
    num_people: int | None = None,
    ring_cameras: int = 4,
    random_area: str | None = None,
    randomize: DomainRandomization | Mapping | str | None = None,
) -> tuple[Rig, dict]:
    the_rig = load_rig(rig, ring_cameras, seed, random_area)  # rig=random's key names its area
    return the_rig, synth_params(the_rig, frames, image_scale, seed, num_people, ring_cameras, DomainRandomization.of(randomize))


def synthesize(
    rig: str,
    out: Path,
    frames: int | None = None,
    image_scale: float = 0.25,
    seed: int = 0,
    num_people: int | None = None,
    ring_cameras: int = 4,
    random_area: str | None = None,
    workers: int = 2,
    overwrite: bool = False,
    progress: bool = True,
    randomize: DomainRandomization | Mapping | str | None = None,
) -> Path:
    """Render the synthetic dataset of ``rig`` into ``out``: "wildtrack", "multiviewx", "ring",
    "random" (a rig drawn from ``seed`` around the area of the rig ``random_area``, default the
    12 x 12 m square) or the path of a rig folder (``dataset.yaml`` + ``calibrations/``, rendered
    at its calibration size on its positionID grid; see :mod:`.rigs`).

    ``frames``: number of frames (default: 400, ring, random and folders 60; wildtrack takes its
    first annotated frames 0, 5, ...). ``num_people``: simulated walkers (multiviewx 40, the
    others 10; wildtrack: its real annotated people unless given). ``ring_cameras``: camera count of the ring and random rigs.
    ``randomize``: domain randomization (:meth:`DomainRandomization.of`: none, full, or a mapping
    of switches; default none, the base renderer).
    A bad rig folder raises DatasetError naming the file before anything is written. ``workers`` processes render
    frames in parallel (1: in this process). Resumes a partial dataset made with the same
    parameters; raises DatasetError if ``out`` holds anything else, unless ``overwrite`` (which
    then deletes the generator's folders there first; with the same parameters it resumes).
    A second process writing the same folder waits for the first (module docstring). Returns ``out``.
    """
    if int(workers) != workers or workers < 1:
        raise ConfigError(f"workers must be a positive integer, got {workers!r}")
    the_rig, params = _rig_and_params(rig, frames, image_scale, seed, num_people, ring_cameras, random_area, randomize)
    out = Path(out)
    with exclusive_lock(out.parent / f".{out.name}.lock"):  # a second writer waits, then finds the frames complete
        _write_dataset(the_rig, out, params, overwrite, workers, progress)
    return out


def _write_dataset(rig: Rig, out: Path, params: dict, overwrite: bool, workers: int, progress: bool) -> None:
    """Write the frames of ``params`` that are not on disk yet, then ``synth.done``."""
    prepare_output(out, params, overwrite)
    write_static_files(out, rig)
    randomize = DomainRandomization.of(params.get("randomize"))
    scene = build_scene(rig, params["frames"], params["seed"], params["num_people"], ground_texel(params["image_scale"]), randomize)
    layout = rig.layout
    todo = [k for k, p in enumerate(scene.people) if not annotation_path(out, layout, p.frame).is_file()]
    if todo:
        renderer = FrameRenderer(scene, tuple(params["image_size"]))
        columns = (TextColumn(f"synthetic {rig.name}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn())
        with Progress(*columns, disable=not progress) as bar:
            task = bar.add_task("frames", total=len(scene.people), completed=len(scene.people) - len(todo))
            if workers == 1:
                for k in todo:
                    write_frame(out, layout, renderer.render(k))
                    bar.advance(task)
            else:
                with _single_threaded_children():
                    ctx = multiprocessing.get_context("spawn")
                    pool = ctx.Pool(min(workers, len(todo)), initializer=_init_worker, initargs=(renderer, out, layout))
                with pool:
                    chunk = max(1, min(4, math.ceil(len(todo) / (8 * workers))))
                    for _ in pool.imap_unordered(_render_and_write, todo, chunksize=chunk):
                        bar.advance(task)
    write_manifest(out, SILHOUETTE_SOURCE)
    write_bytes_atomic(out / DONE, _params_bytes(params))


def wait_for_synthesis(out: Path, timeout_s: float = 6 * 3600.0, poll_s: float = 1.0, **options) -> Path:
    """Wait, without writing anything, until another process has completed the dataset that
    ``synthesize(out=out, **options)`` writes (options other than :data:`PARAMETERS` are ignored).
    Raises DatasetError naming ``out`` after ``timeout_s`` seconds."""
    _, params = _rig_and_params(**{k: v for k, v in options.items() if k in PARAMETERS})
    out = Path(out)
    deadline = time.monotonic() + timeout_s
    while not is_complete(out, params):
        if time.monotonic() > deadline:
            raise DatasetError(
                out,
                f"the synthetic dataset was not completed by the writing process within {timeout_s:.0f} s "
                "(is the data folder shared by every process? render it first with `pvhdet synth`)",
            )
        time.sleep(poll_s)
    return out


@dataclass(frozen=True)
class SyntheticDataset:
    """A synthetic dataset as a data config names it (``data.synth: {_target_:
    pvhdet.simulator.SyntheticDataset, rig: ..., frames: ...}``): the DataModule's data source.
    :meth:`write` renders (or resumes) it at ``root``; :meth:`wait` waits for the process that does.
    Fields are :func:`synthesize`'s options (``randomize``: the ``randomize`` config group's
    DomainRandomization, or a preset name), and ``count``: None renders one dataset at ``root``;
    K renders K of them, ``root/rig_000`` .. ``rig_<K-1>`` (:meth:`folders`), the k-th with seed
    ``seed + k`` (rig=random: K rigs; another rig: K scenes on it)."""

    rig: str
    frames: int | None = None
    image_scale: float = 0.25
    seed: int = 0
    num_people: int | None = None
    ring_cameras: int = 4
    random_area: str | None = None
    count: int | None = None
    workers: int = 2
    progress: bool = True
    randomize: DomainRandomization | Mapping | str | None = None

    def __post_init__(self) -> None:
        if self.count is not None and not (isinstance(self.count, int) and not isinstance(self.count, bool) and self.count >= 1):
            raise ConfigError(f"synth.count must be a positive integer (the number of datasets under data.root), got {self.count!r}")

    def parts(self, root: Path | str) -> list[tuple[Path, dict]]:
        """Each dataset folder under ``root``, in order, with the :func:`synthesize` options that write it."""
        options = {k: v for k, v in asdict(self).items() if k != "count"}
        if self.count is None:
            return [(Path(root), options)]
        return [(Path(root) / f"rig_{k:03d}", options | {"seed": self.seed + k}) for k in range(self.count)]

    def folders(self, root: Path | str) -> list[Path]:
        """The dataset folders written under ``root``, in order."""
        return [folder for folder, _ in self.parts(root)]

    def write(self, root: Path) -> list[Path]:
        """Render (or resume) every folder; one that is complete (its ``synth.done`` records these
        parameters) is left as it is, so a run starts without rebuilding its scenes."""
        for folder, options in self.parts(root):
            _, params = _rig_and_params(**{k: v for k, v in options.items() if k in PARAMETERS})
            if not is_complete(folder, params):
                synthesize(out=folder, **options)
        return self.folders(root)

    def wait(self, root: Path) -> list[Path]:
        return [wait_for_synthesis(out=folder, **options) for folder, options in self.parts(root)]
