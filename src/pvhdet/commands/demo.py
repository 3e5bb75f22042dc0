"""``pvhdet demo``: the paper's comparison on a laptop.

Renders the synthetic Wildtrack-rig dataset (once, cached under ``paths.data_dir``), trains the
baseline (3D feature pulling, no occupancy) and the paper's model (PVH, multiply-and-concatenate)
with the CPU configuration, tests both, tracks both models' test detections (``tracker`` group),
prints the table in the layout of the paper's results table plus MOTA and IDF1, and writes it
(``results.md``, ``results.json``) with figures (heatmaps, views, occupancy, trajectories) into
the run folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import hydra
from hydra import compose
from omegaconf import DictConfig
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
from rich.table import Table

from pvhdet.atomic import write_bytes_atomic
from pvhdet.commands.build import build_datamodule, load_checkpoint, read_metrics
from pvhdet.commands.fit import train_and_test
from pvhdet.commands.track import annotated_tracks, file_detections
from pvhdet.data.formats import DatasetIndex
from pvhdet.geometry import WorldGrid
from pvhdet.hardware import cpu_cores, describe, machine_line
from pvhdet.lit.callbacks import SharedThreads
from pvhdet.metrics import read_frames
from pvhdet.tracking import TrackPoint, frame_tracks, mot_metrics, write_tracks_csv
from pvhdet.viz.tracks import trajectories, trajectories_figure

COLUMNS = ("moda", "modp", "precision", "recall", "mota", "idf1")
HEADERS = ("MODA", "MODP", "Precision", "Recall", "MOTA", "IDF1")


def fit_overrides(cfg: DictConfig, name: str) -> list[str]:
    """The ``pvhdet fit`` overrides of one demo model: the profile's experiment, its overrides and
    the model's (its run folder is set by the caller)."""
    return [f"experiment={cfg.profile.experiment}", *cfg.profile.overrides, *cfg.models[name].overrides,
            f"paths.data_dir={cfg.paths.data_dir}", f"seed={cfg.seed}"]  # fmt: skip


def run_config(cfg: DictConfig, name: str, out: Path) -> DictConfig:
    """The composed fit config of one demo model (what its ``pvhdet fit`` ran with)."""
    return compose("config", overrides=[*fit_overrides(cfg, name), f"paths.output_dir={out / name}", "task_name=demo"])


def train_side_by_side(cfg: DictConfig, run_cfgs: dict[str, DictConfig], out: Path, steps: int) -> dict[str, float]:
    """Fit every model at once, each in its own ``pvhdet fit`` process loading its own data (on a
    2-core CPU two one-thread runs do about 1.9x the work of one two-thread run), with one progress
    bar per model. The cores are shared out evenly (:func:`thread_share`) through ``threads.txt``,
    which every run follows (:class:`pvhdet.lit.callbacks.SharedThreads`): when a run ends, its
    cores go to the runs still going. Each run's output goes to ``<run>/fit.log``; returns each
    model's wall time in seconds."""
    cores, threads_file = cpu_cores(), out / "threads.txt"

    def share_out(running: int) -> int:
        threads = thread_share(cores, running)
        write_bytes_atomic(threads_file, str(threads).encode())
        return threads

    share = share_out(len(run_cfgs))
    env = {**os.environ, **dict.fromkeys(("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"), str(share))}
    quiet = ["data.num_workers=0", "callbacks.progress=null", "trainer.enable_progress_bar=false"]
    follow = [f"+callbacks.threads._target_={SharedThreads.__module__}.SharedThreads", f"+callbacks.threads.path={threads_file}"]
    runs, started, took = {}, time.perf_counter(), {}
    for name in run_cfgs:
        run_dir = out / name
        run_dir.mkdir(parents=True, exist_ok=True)
        log_file = open(run_dir / "fit.log", "w")  # noqa: SIM115 (closed below, when the run ends)
        cmd = [sys.executable, "-m", "pvhdet", "fit", *fit_overrides(cfg, name), *quiet, *follow, f"hydra.run.dir={run_dir}"]
        runs[name] = (subprocess.Popen(cmd, stdout=log_file, stderr=subprocess.STDOUT, env=env), log_file)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns) as bar:
        tasks = {name: bar.add_task(f"fit {name}", total=steps) for name in runs}
        while len(took) < len(runs):
            for name, (proc, log_file) in runs.items():
                bar.update(tasks[name], completed=min(logged_steps(out / name), steps))
                if name not in took and proc.poll() is not None:
                    took[name] = time.perf_counter() - started
                    log_file.close()
                    if proc.returncode:
                        raise RuntimeError(f"pvhdet fit of the demo's {name!r} model failed ({proc.returncode}); see {out / name / 'fit.log'}")
                    bar.update(tasks[name], completed=steps)
                    if len(took) < len(runs):
                        share_out(len(runs) - len(took))
            time.sleep(2)
    return took


def thread_share(cores: int, runs: int) -> int:
    """Threads per run when ``runs`` processes share ``cores`` evenly (at least one each)."""
    return max(1, cores // runs)


def logged_steps(run_dir: Path) -> int:
    """The training steps a run has logged so far (its CSV logger's last step)."""
    rows = (
        [line.split(",") for line in (run_dir / "csv" / "version_0" / "metrics.csv").read_text().splitlines()[1:]]
        if (run_dir / "csv" / "version_0" / "metrics.csv").is_file()
        else []
    )
    return max((int(r[2]) + 1 for r in rows if len(r) > 2 and r[2].isdigit()), default=0)


def table_rows(results: dict[str, dict], labels: dict[str, str]) -> list[list[str]]:
    """One row of cells per model: label, the detection and tracking metrics, train time."""
    return [[labels[name], *(f"{r[c]:.1f}" for c in COLUMNS), f"{r['train_s'] / 60:.1f} min"] for name, r in results.items()]


def markdown_table(rows: list[list[str]]) -> str:
    lines = ["| Method | " + " | ".join(HEADERS) + " | train + test |", "|---" * (len(HEADERS) + 2) + "|"]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in rows])


def track_test_split(cfg: DictConfig, run_dir: Path, index: DatasetIndex) -> tuple[list[TrackPoint], dict[str, float]]:
    """Track a model's test detections (its run folder's detections.csv and frames.txt) and score
    the tracks against the annotated identities (MOT metrics at 1 m); tracks.csv goes beside them."""
    frames = read_frames(run_dir / "frames.txt")
    detections = file_detections(run_dir / "detections.csv", None, index.layout.frame_rate)
    points = hydra.utils.instantiate(cfg.tracker).track(detections)
    write_tracks_csv(run_dir / "tracks.csv", points)
    return points, mot_metrics(annotated_tracks([index], frames), frame_tracks(points), frames)


def trajectories_of(index: DatasetIndex, frames: list[int], tracks: dict[str, list[TrackPoint]], bev: WorldGrid, path: Path) -> Path:
    """The test split's ground-truth trajectories beside each model's tracks."""
    truth = annotated_tracks([index], frames)
    gt = trajectories((f, i, x, y) for f, (ids, xy) in truth.items() for i, (x, y) in zip(ids, xy))
    predicted = {name: trajectories((p.frame, p.track_id, p.x_m, p.y_m) for p in points) for name, points in tracks.items()}
    return trajectories_figure(gt, predicted, bev, path, f"test frames {frames[0]}-{frames[-1]}: trajectories")


def main(cfg: DictConfig) -> dict:
    started = time.perf_counter()
    out = Path(cfg.paths.output_dir)
    run_cfgs = {name: run_config(cfg, name, out) for name in cfg.models}
    first = run_cfgs[next(iter(run_cfgs))]
    dm = build_datamodule(first)  # renders the synthetic data, once
    index = dm.load()
    steps = len(dm.splits()["train"]) // first.data.batch_size * first.trainer.max_epochs
    results, tracks = {}, {}
    if cfg.parallel:
        took = train_side_by_side(cfg, run_cfgs, out, steps)
        for name, run_cfg in run_cfgs.items():
            metrics = read_metrics(Path(run_cfg.paths.output_dir))
            results[name] = {**{c: float(metrics[c]) for c in COLUMNS[:4]}, "train_s": took[name], "run": metrics["run"]}
    else:
        for name, run_cfg in run_cfgs.items():
            start = time.perf_counter()
            metrics = train_and_test(run_cfg)
            results[name] = {**{c: float(metrics[c]) for c in COLUMNS[:4]}, "train_s": time.perf_counter() - start, "run": metrics["run"]}
    for name, run_cfg in run_cfgs.items():
        tracks[name], mot = track_test_split(cfg, Path(run_cfg.paths.output_dir), index)
        results[name].update(mota=100 * mot["MOTA"], idf1=100 * mot["IDF1"], tracking=mot)
    frames = read_frames(Path(run_cfgs[next(iter(run_cfgs))].paths.output_dir) / "frames.txt")
    trajectories_of(index, frames, tracks, dm.bev_grid, out / "figures" / "test_trajectories.png")
    rows = table_rows(results, {name: spec.label for name, spec in cfg.models.items()})
    table = Table(title=f"pvhdet demo ({cfg.profile.name} profile): synthetic Wildtrack rig, test split")
    for col in ("Method", *HEADERS, "time"):
        table.add_column(col, justify="left" if col == "Method" else "right")
    for row in rows:
        table.add_row(*row)
    Console().print(table)
    ran = {f"{r['run']['precision']} ({r['run']['precision_reason']})" for r in results.values()}
    note = f"One seed (seed={cfg.seed}), on {machine_line()}, in {'; '.join(sorted(ran))}. {cfg.seed_note}"
    Console().print(note)
    (out / "results.md").write_text(markdown_table(rows) + "\n\n" + note + "\n")
    figures = [*draw_figures(cfg, run_cfgs, out), out / "figures" / "test_trajectories.png"]
    summary = {"profile": cfg.profile.name, "machine": describe("cpu"), "wall_s": round(time.perf_counter() - started, 1), "results": results}
    (out / "results.json").write_text(json.dumps(summary, indent=2))
    Console().print(f"results and {len(figures)} figures in {out}")
    return results


def draw_figures(cfg: DictConfig, run_cfgs: dict[str, DictConfig], out: Path) -> list[Path]:
    """Best checkpoints of every model on a few test frames: heatmaps, views, occupancy volume."""
    from pvhdet.viz.inspect import sample_figures

    modules = {}
    for name, run_cfg in run_cfgs.items():
        ckpt = next((Path(run_cfg.paths.output_dir) / "checkpoints").glob("epoch*.ckpt"), None)
        ckpt = ckpt or Path(run_cfg.paths.output_dir) / "checkpoints" / "last.ckpt"
        modules[name] = load_checkpoint(ckpt).eval()
    dm = build_datamodule(run_cfgs[list(run_cfgs)[-1]])
    dm.serve(modules[list(run_cfgs)[-1]].net)
    dm.setup("test")
    test = dm.datasets["test"]
    paths = []
    for i in sorted({0, len(test) // 2}):
        paths += sample_figures(modules, test[i], out / "figures", "test")
    return paths
