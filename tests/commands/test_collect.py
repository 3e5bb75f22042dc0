"""`pvhdet collect` on hand-written job folders (the files a finished job leaves, written with the
job writer) whose differences are worked by hand: rows compare within their condition, and the
conditions table says where the hull helps beyond the interval over seeds and frames."""

from __future__ import annotations

import json

import pytest
from omegaconf import OmegaConf

from pvhdet.commands.collect import collect, main
from pvhdet.commands.jobs import write_job
from tests.helpers import CONF

PERFECT, ONE_MISS, TWO_MISSES = (10, 0, 0), (9, 0, 1), (8, 0, 2)  # (tp, fp, fn) of a frame of 10 people


def job(sweep, fusion: str, seed: int, frames: list[tuple[int, int, int]], moda: float, **condition: str) -> None:
    """A finished job folder: job.json by the job writer, metrics.json with the hand-worked MODA,
    per_frame.csv of ``frames`` (frames 0, 1, ... of 10 people)."""
    extra = {"cameras": "+cameras", "masks": "+masks", "people": "data.synth.num_people"}
    overrides = sorted([f"fusion={fusion}", "occupancy=pvh", f"seed={seed}"] + [f"{extra[k]}={v}" for k, v in condition.items()])
    name = ",".join(o.lstrip("+") for o in overrides)
    folder = sweep / name
    folder.mkdir(parents=True)
    choices = {"fusion": fusion, "occupancy": "pvh"} | {k: v for k, v in condition.items() if k in ("cameras", "masks")}
    write_job(folder, {"overrides": overrides, "choices": choices, "config": {}}, wall_s=60.0, resumed=False, machine={"cpu": "test"})
    (folder / "metrics.json").write_text(json.dumps({"moda": moda, "modp": 80.0, "precision": 95.0, "recall": 90.0}))
    rows = "".join(f"{f},{tp},{fp},{fn},{tp + fn},0.0,{tp + fp}\n" for f, (tp, fp, fn) in enumerate(frames))
    (folder / "per_frame.csv").write_text("frame,tp,fp,fn,n_gt,modp_sum,n_pred\n" + rows)


@pytest.fixture
def sweep(tmp_path):
    s = tmp_path / "sweep"
    for seed in (0, 1):
        # Default condition: baseline 90 (one miss a frame), PVH 100 in both seeds: +10 in every draw.
        job(s, "none", seed, [ONE_MISS, ONE_MISS], 90.0)
        job(s, "mult_concat", seed, [PERFECT, PERFECT], 100.0)
        # cameras=half: baseline 100; PVH 100 (seed 0) and 80 (seed 1): -10 pooled; the seed draws
        # {0,0} 0, {0,1} -10, {1,1} -20 -> [-20, 0]; each frame draw keeps the seeds: frame-only [-10, -10].
        job(s, "none", seed, [PERFECT, PERFECT], 100.0, cameras="half")
        job(s, "mult_concat", seed, [PERFECT, PERFECT] if seed == 0 else [TWO_MISSES, TWO_MISSES], 100.0 if seed == 0 else 80.0, cameras="half")
        # masks=rendered, PVH only (the baseline reads no masks): 95 against the default baseline's 90.
        job(s, "mult_concat", seed, [ONE_MISS, PERFECT], 95.0, masks="rendered")
        # 20 people, PVH only: no baseline under that condition, so no condition row.
        job(s, "mult_concat", seed, [PERFECT, PERFECT], 100.0, people="20")
    (s / "unfinished" / ".hydra").mkdir(parents=True)
    (s / "unfinished" / ".hydra" / "hydra.yaml").write_text("hydra: {}\n")
    return s


def test_conditions_compare_within_their_condition_and_say_whether_the_hull_helps(sweep):
    result = collect(sweep, resamples=2000, block_frames=10)
    conditions = {c["condition"]: c for c in result["conditions"]}
    assert set(conditions) == {"default", "cameras=half", "masks=rendered"}
    expected = {"default": (10.0, 10.0, 10.0), "cameras=half": (-10.0, -20.0, 0.0), "masks=rendered": (5.0, 5.0, 5.0)}
    for name, (diff, low, high) in expected.items():
        h = conditions[name]["hierarchical"]
        assert (h["difference"], h["ci_low"], h["ci_high"]) == pytest.approx((diff, low, high)), name
    assert (conditions["cameras=half"]["frame_only"]["ci_low"], conditions["cameras=half"]["frame_only"]["ci_high"]) == pytest.approx((-10, -10))
    assert conditions["default"]["verdict"].startswith("the hull helps: +10.00")
    assert conditions["cameras=half"]["verdict"].startswith("not resolved: -10.00 [-20.00, +0.00] includes 0")
    assert conditions["masks=rendered"]["control_moda"] == 90.0  # the default baseline stands in
    # The main table: each row against the baseline of its own condition.
    rows = {r["label"]: r for r in result["rows"]}
    assert rows["Mult & Concat PVH, cameras=half"]["vs"]["fusion=none"]["frame_only"]["difference"] == pytest.approx(-10.0)
    assert rows["Mult & Concat PVH, masks=rendered"]["vs"]["fusion=none"]["frame_only"]["difference"] == pytest.approx(5.0)
    assert rows["Mult & Concat PVH, data.synth.num_people=20"]["vs"]["fusion=none"] == "-"
    assert result["unfinished"] == ["unfinished"]


def test_collect_writes_the_tables_the_method_and_the_figures(sweep, tmp_path):
    out = tmp_path / "out"
    job(sweep, "mult_concat", 0, [PERFECT, PERFECT], 100.0, people="80")  # a row of one seed: no spread to show
    main(OmegaConf.merge(OmegaConf.load(CONF / "collect.yaml"), {"dir": str(sweep), "out": str(out), "resamples": 500}))  # the command's config
    text = (out / "results.md").read_text()
    assert "| Mult & Concat PVH, data.synth.num_people=80 | 1 | 100.0 | 80.0 | 95.0 | 90.0 |" in text
    assert "| Mult & Concat PVH, data.synth.num_people=20 | 2 | 100.0 ± 0.0 |" in text
    assert "500 resamples each" in text and "blocks of 10 consecutive frames" in text
    assert "(2 test frames in 1 scene(s): 1 block (one block: its frames are not resampled, only the seeds))" in text  # 2 frames < 10
    assert "- **cameras=half**: not resolved: -10.00 [-20.00, +0.00]" in text
    assert (out / "conditions.png").stat().st_size > 0 and (out / "results.png").stat().st_size > 0
    assert len(list((out / "jobs").glob("*/per_frame.csv"))) == 13  # the finished jobs' files, for committing


def test_collect_into_the_folder_that_holds_the_sweep(sweep, tmp_path):
    """The README's layout: the sweep runs into <out>/jobs and is collected into <out>."""
    out = tmp_path / "results"
    out.mkdir()
    sweep.rename(out / "jobs")
    before = sorted((p.relative_to(out), p.read_bytes()) for p in (out / "jobs").rglob("*") if p.is_file())
    main(OmegaConf.merge(OmegaConf.load(CONF / "collect.yaml"), {"dir": str(out / "jobs"), "out": str(out), "resamples": 200}))
    assert "- **cameras=half**: not resolved" in (out / "results.md").read_text()
    assert sorted((p.relative_to(out), p.read_bytes()) for p in (out / "jobs").rglob("*") if p.is_file()) == before


def test_tracking_scores_of_jobs_become_the_rows_mota_and_idf1(sweep, tmp_path):
    """track_metrics.json beside a job (pvhdet track into the job folder) adds MOTA and IDF1 to its
    row: baseline seeds 0 / 1 at MOTA 0.80 / 0.90 and IDF1 0.70 / 0.76 give 85.0 ± 7.1 and
    73.0 ± 4.2 (sample std: 0.1 / sqrt 2, 0.06 / sqrt 2); the PVH row has one seed of two
    tracked, which the cell says (one seed: no spread); untracked rows show '-'. The file is copied with the job's."""
    default = [p for p in sweep.iterdir() if p.name.startswith("fusion=") and p.name.count(",") == 2]
    scores = {
        "fusion=none,occupancy=pvh,seed=0": (0.80, 0.70),
        "fusion=none,occupancy=pvh,seed=1": (0.90, 0.76),
        "fusion=mult_concat,occupancy=pvh,seed=0": (0.95, 0.9),
    }
    for folder in default:
        if folder.name in scores:
            mota, idf1 = scores[folder.name]
            (folder / "track_metrics.json").write_text(json.dumps({"MOTA": mota, "IDF1": idf1, "HOTA": 0.5}))
    rows = {r["label"]: r for r in collect(sweep, resamples=100, block_frames=10)["rows"]}
    baseline = rows["Baseline"]["tracking"]
    assert baseline["seeds"] == 2
    assert baseline["MOTA"] == pytest.approx((85.0, 0.1 / 2**0.5 * 100)) and baseline["IDF1"] == pytest.approx((73.0, 0.06 / 2**0.5 * 100))
    assert rows["Mult & Concat PVH"]["tracking"]["seeds"] == 1 and rows["Baseline, cameras=half"]["tracking"] is None
    out = tmp_path / "out"
    main(OmegaConf.merge(OmegaConf.load(CONF / "collect.yaml"), {"dir": str(sweep), "out": str(out), "resamples": 100}))
    table = {line.split(" | ")[0].lstrip("| "): line.split(" | ") for line in (out / "results.md").read_text().splitlines() if line.startswith("| ")}
    assert table["Configuration"][6:8] == ["MOTA", "IDF1"]
    assert table["Baseline"][6:8] == ["85.0 ± 7.1", "73.0 ± 4.2"]
    assert table["Mult & Concat PVH"][6] == "95.0 (1 of 2 seeds)" and table["Baseline, cameras=half"][6] == "-"
    assert len(list((out / "jobs").glob("*/track_metrics.json"))) == 3
    # Conditions: tracking differences need two seeds tracked on both sides; with PVH seed 1 at
    # MOTA 0.97 the default condition's differences are 15 and 7: mean 11, std 4 sqrt 2, so the
    # t interval (1 dof, 12.7062) is 11 -+ 12.7062 x 4.
    assert {c["condition"]: c["tracking"] for c in collect(sweep, resamples=100, block_frames=10)["conditions"]}["default"] is None
    (sweep / "fusion=mult_concat,occupancy=pvh,seed=1" / "track_metrics.json").write_text(json.dumps({"MOTA": 0.97, "IDF1": 0.8}))
    conditions = {c["condition"]: c for c in collect(sweep, resamples=100, block_frames=10)["conditions"]}
    mota = conditions["default"]["tracking"]["MOTA"]
    assert (mota["difference"], mota["ci_low"], mota["ci_high"]) == pytest.approx((11.0, 11.0 - 12.7062 * 4, 11.0 + 12.7062 * 4), abs=1e-3)
    assert conditions["cameras=half"]["tracking"] is None
