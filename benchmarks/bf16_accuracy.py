"""Does bf16 inference change the test result? The same checkpoints tested in fp32 and bf16.

For each ``name=checkpoint`` given, runs ``pvhdet test experiment=<experiment> <model overrides>
ckpt_path=<checkpoint> trainer.precision=<p>`` for p in 32-true and bf16-mixed, and reports
MODA, MODP, precision, recall and the wall time of each, and the MODA difference (target:
within 0.5 points). The default checkpoints are the two models of the newest ``pvhdet demo``
run under ``outputs/demo/`` (run it first). Prints a table and writes ``benchmarks/results/bf16_accuracy.json``.

Run: ``python benchmarks/bf16_accuracy.py [--demo outputs/demo/<date_time>]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

MODELS = {"baseline": ["occupancy=none", "fusion=none"], "pvh": ["occupancy=pvh", "fusion=mult_concat"]}
PRECISIONS = ("32-true", "bf16-mixed")


def test_once(ckpt: Path, overrides: list[str], precision: str, experiment: str, out: Path) -> dict:
    args = [
        f"experiment={experiment}",
        *overrides,
        f"ckpt_path={ckpt}",
        f"trainer.precision={precision}",
        "callbacks.figures=null",
        f"hydra.run.dir={out}",
    ]
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pvhdet.cli", "test", *args], check=True, capture_output=True)
    return {**json.loads((out / "metrics.json").read_text()), "wall_s": time.perf_counter() - start}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    runs = sorted(Path("outputs/demo").glob("*/results.json"))
    parser.add_argument("--demo", type=Path, default=runs[-1].parent if runs else Path("outputs/demo"), help="a `pvhdet demo` run folder")
    parser.add_argument("--experiment", default="cpu_synthetic")
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/bf16_accuracy.json"))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, overrides in MODELS.items():
            ckpt = next(iter(sorted((args.demo / name / "checkpoints").glob("epoch*.ckpt"))), None)
            if ckpt is None:
                sys.exit(f"no best checkpoint in {args.demo / name / 'checkpoints'}: run `pvhdet demo` first")
            result = {p: test_once(ckpt, overrides, p, args.experiment, Path(tmp) / f"{name}-{p}") for p in PRECISIONS}
            rows.append(
                {"model": name, "checkpoint": str(ckpt), **result, "moda_difference": result["bf16-mixed"]["moda"] - result["32-true"]["moda"]}
            )
    table = Table(title=f"bf16 vs fp32 test metrics ({args.experiment})")
    for column in ("model", "precision", "MODA", "MODP", "precision %", "recall", "wall s"):
        table.add_column(column)
    for row in rows:
        for p in PRECISIONS:
            m = row[p]
            table.add_row(row["model"], p, *(f"{m[k]:.2f}" for k in ("moda", "modp", "precision", "recall")), f"{m['wall_s']:.1f}")
    Console().print(table)
    for row in rows:
        print(f"{row['model']}: bf16 - fp32 MODA = {row['moda_difference']:+.2f} points (target within 0.5)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"experiment": args.experiment, "rows": rows}, indent=2))
    print(f"JSON: {args.out}")


if __name__ == "__main__":
    main()
