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

from pvhdet.metrics.statistics import hierarchical_difference, mean_std, paired_difference, read_per_frame, seed_difference

JOBS = Path(__file__).resolve().parent / "jobs"


def job(condition: str, fusion: str, seed: int) -> Path:
    """A job folder of the sweep: ``condition`` is "" (the default) or e.g. "+masks=rendered,"."""
    return JOBS / f"{condition}experiment=evidence_multiviewx,fusion={fusion},occupancy=pvh,seed={seed}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("masks", help="the condition's mask source: rendered or background")
    condition = f"+masks={parser.parse_args().masks},"
    seeds = [s for s in range(10) if (job(condition, "mult_concat", s) / "per_frame.csv").exists()]
    mine = {s: read_per_frame(job(condition, "mult_concat", s) / "per_frame.csv") for s in seeds}
    moda = [json.loads((job(condition, "mult_concat", s) / "metrics.json").read_text())["moda"] for s in seeds]
    m, sd = mean_std(moda)
    print(f"{condition[1:-1]} PVH, seeds {seeds}: MODA {[round(v, 1) for v in moda]}, {m:.1f} +- {sd:.1f}")
    for name, fusion in (("the maskrcnn_like PVH", "mult_concat"), ("the baseline", "none")):
        reference = {s: read_per_frame(job("", fusion, s) / "per_frame.csv") for s in seeds}
        d = hierarchical_difference(mine, reference)
        f = paired_difference(list(mine.values()), list(reference.values()))
        print(
            f"  minus {name}: {d['difference']:+.2f} [{d['ci_low']:+.2f}, {d['ci_high']:+.2f}] (frame-only [{f['ci_low']:+.2f}, {f['ci_high']:+.2f}])"
        )
        for key in ("MOTA", "IDF1"):
            a, b = (
                {s: json.loads((job(c, fu, s) / "track_metrics.json").read_text())[key] * 100 for s in seeds}
                for c, fu in ((condition, "mult_concat"), ("", fusion))
            )
            t = seed_difference(a, b)
            m, sd = mean_std(a.values())
            print(f"    {key} {m:.1f} +- {sd:.1f}, minus {name} {t['difference']:+.1f} [{t['ci_low']:+.1f}, {t['ci_high']:+.1f}]")


if __name__ == "__main__":
    main()
