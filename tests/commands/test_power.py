"""`pvhdet power`: study sizes rounded up to whole test scenes and their compute, worked by hand,
and the components of a pilot sweep's job files."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from pvhdet.commands.power import main
from pvhdet.errors import ConfigError
from pvhdet.metrics.power import components
from pvhdet.metrics.statistics import read_per_frame
from tests.commands.test_collect import ONE_MISS, PERFECT, TWO_MISSES, job
from tests.helpers import CONF


def power(**options):
    return main(OmegaConf.merge(OmegaConf.load(CONF / "power.yaml"), options))


def test_a_plan_from_stated_components_in_whole_scenes_with_its_compute(tmp_path):
    rows = power(assume={"seed": 0.2, "frame": 2.0, "residual": 8.0}, seeds_range=[2, 5], train_min=10, test_s_per_frame=0.6, out=str(tmp_path))
    five = next(r for r in rows if r["seeds"] == 5)
    # (0.5 / 1.96)^2 - 0.2 / 5 = 0.025077 per frame budget; (2 + 8 / 5) / 0.025077 = 143.6 -> 144
    # frames -> 4 scenes of 40 = 160 frames; a job 10 + 0.6 * 160 / 60 = 11.6 min; 2 rows x 5 seeds.
    assert (five["frames"], five["scenes"]) == (160, 4)
    assert (five["job_min"], five["total_h"]) == pytest.approx((11.6, 2 * 5 * 11.6 / 60))
    two = next(r for r in rows if r["seeds"] == 2)  # 1.96 sqrt(0.2 / 2) = 0.62 > 0.5: frames cannot help
    assert two["frames"] is None and two["floor"] == pytest.approx(0.6198, abs=1e-3)
    assert "| 5 (asked) | 160 (4) |" in (tmp_path / "power.md").read_text()


def test_a_pilots_components_come_from_its_job_files(tmp_path):
    sweep = tmp_path / "pilot"
    for seed, frames in ((0, [PERFECT] * 10 + [ONE_MISS] * 10), (1, [TWO_MISSES] * 5 + [PERFECT] * 15)):
        job(sweep, "mult_concat", seed, frames, 0.0)
        job(sweep, "none", seed, [ONE_MISS] * 20, 0.0)
    rows = power(dir=str(sweep), seeds_range=[5, 5])
    runs = {str(s): read_per_frame(sweep / f"fusion=mult_concat,occupancy=pvh,seed={s}" / "per_frame.csv") for s in (0, 1)}
    reference = {str(s): read_per_frame(sweep / f"fusion=none,occupancy=pvh,seed={s}" / "per_frame.csv") for s in (0, 1)}
    c = components(runs, reference, 10)
    assert rows[0]["floor"] == pytest.approx(1.959964 * (c.seed / 5) ** 0.5)
    with pytest.raises(ConfigError, match="2 whole blocks"):
        power(dir=str(sweep), block_frames=15)
    # Another condition in the same folder (here: other cameras, other frames) leaves the default
    # condition's components as they were, and is the pilot when it is named.
    for seed in (0, 1):
        job(sweep, "mult_concat", seed, [PERFECT] * 20 if seed == 0 else [ONE_MISS] * 5 + [PERFECT] * 15, 0.0, cameras="half")
        job(sweep, "none", seed, [TWO_MISSES] * 10 + [ONE_MISS] * 10, 0.0, cameras="half")
    assert power(dir=str(sweep), seeds_range=[5, 5])[0]["floor"] == pytest.approx(rows[0]["floor"])
    half = {
        f: {str(s): read_per_frame(sweep / f"cameras=half,fusion={f},occupancy=pvh,seed={s}" / "per_frame.csv") for s in (0, 1)}
        for f in ("mult_concat", "none")
    }
    named = components(half["mult_concat"], half["none"], 10)
    assert named != c  # another condition, other components
    assert power(dir=str(sweep), condition={"cameras": "half"}, seeds_range=[5, 5])[0]["floor"] == pytest.approx(1.959964 * (named.seed / 5) ** 0.5)
