"""A ``masks`` condition of the evidence sweep against the default condition, seeds paired
(README "Where the hull helps": ``masks=background`` and ``masks=rendered``), from the committed
job files alone: ``python experiments/results/evidence_multiviewx/masks_vs_default.py <rendered|background>``.

The PVH (Mult & Concat) trained and tested on the condition's masks minus the same seeds' PVH on
the default ``maskrcnn_like`` masks, and minus the same seeds' baseline: MODA by the hierarchical
bootstrap (seeds paired, then blocks of 10 frames; 2000 resamples) beside the frame-only interval,
and the tracked MOTA and IDF1 (``track_metrics.json``) by a paired t interval over the seeds.
``pvhdet collect`` gives the baseline difference too (``results.md``); the PVH one is only here."""

import argparse
import json
from pathlib import Path

import numpy as np
from scipy import stats

from pvhdet.metrics.statistics import hierarchical_difference, mean_std, paired_difference, read_per_frame

JOBS = Path(__file__).resolve().parent / "jobs"


def job(condition: str, fusion: str, seed: int) -> Path:
    """A job folder of the sweep: ``condition`` is "" (the default) or e.g. "+masks=rendered,"."""
    return JOBS / f"{condition}experiment=evidence_multiviewx,fusion={fusion},occupancy=pvh,seed={seed}"


def paired_t(a: list[float], b: list[float]) -> tuple[float, float, float]:
    """Mean of ``a - b`` and its 95 % Student t interval over the pairs."""
    d = np.asarray(a) - np.asarray(b)
    half = stats.t.ppf(0.975, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
    return float(d.mean()), float(d.mean() - half), float(d.mean() + half)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("masks", help="the condition's mask source: rendered or background")
    condition = f"+masks={parser.parse_args().masks},"
    seeds = [s for s in range(10) if (job(condition, "mult_concat", s) / "per_frame.csv").exists()]
    mine = {s: read_per_frame(job(condition, "mult_concat", s) / "per_frame.csv") for s in seeds}
    moda = [json.loads((job(condition, "mult_concat", s) / "metrics.json").read_text())["moda"] for s in seeds]
    print(f"{condition[1:-1]} PVH, seeds {seeds}: MODA {[round(m, 1) for m in moda]}, {mean_std(moda)[0]:.1f} +- {mean_std(moda)[1]:.1f}")
    for name, fusion in (("the maskrcnn_like PVH", "mult_concat"), ("the baseline", "none")):
        reference = {s: read_per_frame(job("", fusion, s) / "per_frame.csv") for s in seeds}
        d = hierarchical_difference(mine, reference)
        f = paired_difference(list(mine.values()), list(reference.values()))
        print(
            f"  minus {name}: {d['difference']:+.2f} [{d['ci_low']:+.2f}, {d['ci_high']:+.2f}] (frame-only [{f['ci_low']:+.2f}, {f['ci_high']:+.2f}])"
        )
        for key in ("MOTA", "IDF1"):
            a, b = (
                [json.loads((job(c, fu, s) / "track_metrics.json").read_text())[key] * 100 for s in seeds]
                for c, fu in ((condition, "mult_concat"), ("", fusion))
            )
            print(f"    {key} {np.mean(a):.1f} +- {np.std(a, ddof=1):.1f}, minus {name} {'{:+.1f} [{:+.1f}, {:+.1f}]'.format(*paired_t(a, b))}")


if __name__ == "__main__":
    main()
