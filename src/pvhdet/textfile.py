"""Checked reading of the package's small CSV result files (detections, tracks): a fixed header,
one record a line, every bad field reported as a :class:`pvhdet.errors.DatasetError` naming the
file and the line. Blank lines are ignored."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

from pvhdet.errors import DatasetError


def csv_rows(path: Path, header: tuple[str, ...]) -> Iterator[tuple[int, list[str]]]:
    """(line number, fields) of every non-blank data line of ``path``, after checking its header."""
    try:
        text = path.read_text()
    except (OSError, ValueError) as exc:  # ValueError: bad UTF-8
        raise DatasetError(path, f"cannot read file ({exc.__class__.__name__}: {exc})") from None
    lines = text.splitlines()
    first = lines[0] if lines else ""
    if tuple(f.strip() for f in first.split(",")) != header:
        raise DatasetError(path, f"line 1: expected the header {','.join(header)!r}, got {first!r}")
    for line, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        fields = raw.split(",")
        if len(fields) != len(header):
            raise DatasetError(path, f"line {line}: expected {len(header)} fields ({','.join(header)}), got {len(fields)}")
        yield line, fields


def integer_field(text: str, name: str, path: Path, line: int) -> int:
    """``text`` as an integer >= 0, or DatasetError naming ``path``, ``line`` and the field."""
    try:
        value = int(text)
    except ValueError:
        raise DatasetError(path, f"line {line}: {name} must be an integer, got {text!r}") from None
    if value < 0:
        raise DatasetError(path, f"line {line}: {name} must be >= 0, got {value}")
    return value


def number_field(text: str, name: str, path: Path, line: int) -> float:
    """``text`` as a finite float, or DatasetError naming ``path``, ``line`` and the field."""
    try:
        value = float(text)
    except ValueError:
        raise DatasetError(path, f"line {line}: {name} must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise DatasetError(path, f"line {line}: {name} must be finite, got {text!r}")
    return value
