"""Test fixtures: the real calibration/annotation fixtures in ../shared, a shared data folder, and the
CLI runs several test modules inspect (a smoke fit, a short training run that learns); how the
suite is split between pytest-xdist workers (``make test`` runs two)."""

from __future__ import annotations

import os
from pathlib import Path

if os.environ.get("PYTEST_XDIST_WORKER"):  # one thread per worker (and the CLI runs it starts): the workers share the cores
    for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

import pytest

from tests.helpers import LEARN
from tests.helpers import run_cli as run

os.environ.setdefault("PVHDET_OFFLINE", "1")  # never try to download weights in tests

SHARED_RUNS = {"smoke_run", "learned"}  # session fixtures: the tests that use them share one worker


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items) -> None:
    """Under ``pytest -n N --dist loadgroup``: each module's tests stay on one worker (its module
    fixtures are built once), and every test of a trained session fixture joins one group (the
    training runs once). Without xdist the marks do nothing."""
    for item in items:
        group = "trained" if SHARED_RUNS & set(item.fixturenames) else item.module.__name__
        item.add_marker(pytest.mark.xdist_group(group))


SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "datasets"


def shared_dataset(name: str) -> Path:
    root = SHARED / name
    if not root.is_dir():
        pytest.skip(f"real {name} fixture not found at {root}")
    return root


@pytest.fixture(scope="session")
def wildtrack_root() -> Path:
    return shared_dataset("wildtrack")


@pytest.fixture(scope="session")
def multiviewx_root() -> Path:
    return shared_dataset("multiviewx")


@pytest.fixture(scope="session")
def data_dir(tmp_path_factory) -> Path:
    """A data folder shared by the tests that render synthetic datasets through the CLI."""
    return tmp_path_factory.mktemp("data")


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory, data_dir) -> Path:
    out = tmp_path_factory.mktemp("smoke_run")
    run(["fit", "experiment=smoke", f"paths.data_dir={data_dir}", f"hydra.run.dir={out}", "occupancy=pvh", "fusion=mult_concat"])
    return out


@pytest.fixture(scope="session")
def learned(data_dir, tmp_path_factory) -> Path:
    """A short real training run (10 epochs on a 40-frame ring rig) and its untrained twin."""
    out = tmp_path_factory.mktemp("learned")
    common = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/learn_ring", *LEARN]
    run(["fit", *common, "trainer.max_epochs=0", f"hydra.run.dir={out / 'untrained'}"])
    run(["fit", *common, "trainer.max_epochs=10", f"hydra.run.dir={out / 'trained'}"])
    return out
