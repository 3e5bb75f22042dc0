"""``pvhdet power [<pilot sweep>]``: the seeds and test frames a MODA difference needs for an interval
of a given half-width, and the compute that takes (:mod:`pvhdet.metrics.power`).

The variance components come from a pilot (the treatment and control jobs of a sweep folder or
of committed job files, as ``pvhdet collect`` reads them) or are stated (``assume``). For each
seed count it gives the test frames needed (rounded up to whole test scenes), the half-width's
floor with unlimited frames, and, given the training minutes per job and the test seconds per
frame, the compute per job and for the study (``rows`` configurations x seeds jobs).
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import asdict
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pvhdet.commands.collect import by_seed, condition_axes, load_jobs, matching, swept_axes
from pvhdet.commands.jobs import parse_condition
from pvhdet.errors import ConfigError
from pvhdet.metrics.power import Components, components, plan

log = logging.getLogger(__name__)


def pilot_components(cfg: DictConfig) -> tuple[Components, str]:
    """The components of the pilot at ``cfg.dir`` (treatment minus control under ``condition``,
    or the default condition: the jobs without the sweep's other axes) or of ``cfg.assume``, and
    a line saying where they come from."""
    if cfg.get("dir"):
        jobs = [j for j in load_jobs(Path(cfg.dir)) if j["finished"]]
        # One condition: the one named, every other swept axis absent (the default condition
        # where none is named), as collect's conditions table takes it.
        wanted = parse_condition(cfg.condition) if cfg.get("condition") else {}
        narrow = "".join(f",{k}={v}" for k, v in wanted.items())
        values = {k: wanted.get(k) for k in condition_axes(swept_axes(jobs), [cfg.treatment, cfg.control])}
        runs = matching(jobs, cfg.treatment, values, set())
        reference = matching(jobs, cfg.control, values, set())
        if not runs or not reference:
            raise ConfigError(f"no finished jobs of `{cfg.treatment}{narrow}` and `{cfg.control}{narrow}` under {cfg.dir}")
        try:
            c = components(by_seed(runs), by_seed(reference), cfg.block_frames)
        except ValueError as err:  # too few seeds or frames for the components
            raise ConfigError(f"the pilot {cfg.dir}: {err}") from None
        frames = len(runs[0]["per_frame"])
        return c, f"pilot {cfg.dir}: `{cfg.treatment}` minus `{cfg.control}`{narrow}, {len(runs)} + {len(reference)} seeds, {frames} test frames"
    if not cfg.get("assume"):
        raise ConfigError("give a pilot sweep (dir=<folder>) or the components (assume={seed: .., frame: .., residual: ..})")
    return Components(**OmegaConf.to_container(cfg.assume)), "stated assumptions (assume=...)"


def main(cfg: DictConfig) -> list[dict]:
    c, source = pilot_components(cfg)
    rows = plan(c, cfg.half_width, range(cfg.seeds_range[0], cfg.seeds_range[1] + 1), cfg.z)
    timed = cfg.get("train_min") is not None and cfg.get("test_s_per_frame") is not None
    for r in rows:
        if r["frames"] is not None:
            r["scenes"] = math.ceil(r["frames"] / cfg.frames_per_scene)
            r["frames"] = r["scenes"] * cfg.frames_per_scene
            if timed:
                r["job_min"] = cfg.train_min + cfg.test_s_per_frame * r["frames"] / 60
                r["total_h"] = cfg.rows * r["seeds"] * r["job_min"] / 60
    lines = [
        f"Components ({source}), MODA points²: seed {c.seed:.3f}; per frame, in blocks of {cfg.block_frames} frames: "
        f"frame {c.frame:.3f}, seed x frame {c.residual:.3f}.",
        f"Target: 95 % half-width <= {cfg.half_width} MODA (z = {cfg.z}); test frames in whole scenes of {cfg.frames_per_scene}; "
        + (
            f"a job trains in {cfg.train_min} min and tests at {cfg.test_s_per_frame} s a frame; {cfg.rows} rows per seed."
            if timed
            else "no compute given (train_min, test_s_per_frame)."
        ),
        "",
        "| seeds | test frames (scenes) | half-width floor (unlimited frames) |" + (" compute per job (min) | total (h) |" if timed else ""),
        "|---|---|---|" + ("---|---|" if timed else ""),
    ]
    for r in rows:
        need = f"{r['frames']} ({r['scenes']})" if r["frames"] is not None else "not reachable"
        cost = (f" {r['job_min']:.1f} | {r['total_h']:.1f} |" if r["frames"] is not None else " - | - |") if timed else ""
        lines.append(f"| {r['seeds']}{' (asked)' if r['seeds'] == cfg.seeds else ''} | {need} | {r['floor']:.2f} |{cost}")
    text = "\n".join(lines) + "\n"
    print(text)
    if cfg.get("out"):
        out = Path(cfg.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "power.md").write_text(text)
        (out / "power.json").write_text(
            json.dumps({"source": source, "components": asdict(c), "plan": rows, "settings": OmegaConf.to_container(cfg)}, indent=2)
        )
    return rows
