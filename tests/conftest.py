"""Test fixtures: paths of the real calibration/annotation fixtures in ../shared."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # tests/helpers.py
os.environ.setdefault("PVHDET_OFFLINE", "1")  # never try to download weights in tests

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
