"""The MODA tests' helper: compare a result dict with hand-worked values."""

from __future__ import annotations

import math

import pytest


def check(result: dict, **expected: float) -> None:
    for name, value in expected.items():
        if math.isnan(value):
            assert math.isnan(result[name]), name
        else:
            assert result[name] == pytest.approx(value, abs=1e-4), name
