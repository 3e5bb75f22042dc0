"""Every packaged experiment and every option of every config group composes."""

from __future__ import annotations

import pytest

from tests.helpers import CONF, compose_cfg

EXPERIMENTS = sorted(p.stem for p in (CONF / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_every_experiment_composes(experiment):
    cfg = compose_cfg([f"experiment={experiment}"])
    assert cfg.data._target_.endswith("MultiviewDataModule")
    h, w = cfg.data.input_size
    assert h % 16 == 0 and w % 16 == 0


@pytest.mark.parametrize("group", ["data", "encoder", "lifter", "occupancy", "fusion", "decoder", "trainer", "logger"])
def test_every_group_option_composes(group):
    for option in sorted(p.stem for p in (CONF / group).glob("*.yaml")):
        cfg = compose_cfg([f"{group}={option}"])
        assert cfg[group] is not None
