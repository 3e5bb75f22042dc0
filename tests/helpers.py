"""Shared test helpers: composed configs and tiny modules, running the CLI."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import open_dict

from pvhdet.geometry import WorldGrid
from tests.cli_server import CliServer

REPO = Path(__file__).resolve().parents[1]
CONF = REPO / "src" / "pvhdet" / "conf"
TINY_BEV = WorldGrid(origin=(-2.0, -2.0), cell=0.2, nx=20, ny=20)
TARGET_BEV = WorldGrid(origin=(-3.0, -9.0), cell=0.1, nx=60, ny=180)  # BEV of the target/decoding tests
# The short training run of tests/conftest.py::learned (the PVH model, without figures).
LEARN = ["occupancy=pvh", "fusion=mult_concat", "callbacks.figures=null", "data.synth.frames=40"]
CLI_SERVER = CliServer()  # started on the first run_cli
SCORES = ("moda", "modp", "precision", "recall", "tp", "fp", "fn", "n_gt")  # the counts and scores of metrics.json


def run_cli(args, check: bool = True, timeout: float = 900, fresh: bool = False) -> subprocess.CompletedProcess:
    """Run ``pvhdet <args>`` as a process of its own from the repository root; raise with its output
    on failure. ``fresh``: in a new interpreter (``python -m pvhdet.cli``), for what a forked child
    cannot stand in for (Lightning's DDP launcher); otherwise forked from the preloaded
    :mod:`tests.cli_server`."""
    args = list(map(str, args))
    if fresh:
        proc = subprocess.run([sys.executable, "-m", "pvhdet.cli", *args], capture_output=True, text=True, timeout=timeout, cwd=REPO)
    else:
        proc = CLI_SERVER.run(args, timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"pvhdet {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}")
    return proc


def compose_cfg(overrides: list[str]):
    """The main config composed with ``overrides`` (as ``pvhdet fit`` would, without running)."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=["task_name=test", *overrides], return_hydra_config=True)
    with open_dict(cfg):
        cfg.paths.output_dir = "/tmp/unused"
    return cfg


def module_for(overrides: list[str]):
    """A tiny DetectorLitModule (8 channels) on ``TINY_BEV`` built the way ``pvhdet fit`` builds it."""
    cfg = compose_cfg(["encoder.out_channels=8", "decoder.out_channels=8", "model.bev_channels=8", *overrides])
    from pvhdet.commands.build import build_module

    class FakeGrids:  # what build_module reads from and tells a DataModule
        bev_grid = TINY_BEV
        position_grid = WorldGrid(origin=(-2.0, -2.0), cell=0.025, nx=160, ny=160)

        def serve(self, net) -> None:
            pass

    return build_module(cfg, FakeGrids())
