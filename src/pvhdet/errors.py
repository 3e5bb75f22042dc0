"""The package's exception types. Every error raised on bad input names the offending file."""

from __future__ import annotations

from pathlib import Path


class PvhdetError(Exception):
    """Base class of pvhdet's own errors; the CLI prints these as one line and exits non-zero."""


def one_line(text: str) -> str:
    """``text`` with every run of whitespace (newlines from YAML, OpenCV, torch...) as one space."""
    return " ".join(text.split())


class DatasetError(PvhdetError, ValueError):
    """A dataset on disk is malformed: missing folders or files, bad calibration, bad annotation."""

    def __init__(self, path: Path | str, problem: str) -> None:
        self.path = Path(path)
        self.problem = one_line(problem)
        super().__init__(f"{self.path}: {self.problem}")


class ConfigError(PvhdetError, ValueError):
    """A configuration value is inconsistent with the data or with another value."""


class CheckpointError(PvhdetError):
    """A checkpoint file cannot be read, or was not written by pvhdet."""

    def __init__(self, path: Path | str, problem: str) -> None:
        self.path = Path(path)
        super().__init__(f"{self.path}: {one_line(problem)}")
