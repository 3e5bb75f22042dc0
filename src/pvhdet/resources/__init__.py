"""Packaged data the package needs at run time: the real Wildtrack and MultiviewX calibrations and
Wildtrack's annotated positions (sources and citations: ATTRIBUTION.md). :func:`resource_path`
finds them; this package is the lowest layer, so every other part may use it."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def resource_path(*parts: str) -> Path:
    """A packaged file or folder under ``pvhdet/resources`` (pvhdet is installed as plain files)."""
    return Path(str(files("pvhdet").joinpath("resources", *parts)))
