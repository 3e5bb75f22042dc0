"""Two ways to OpenVINO IR, timed side by side: the IR converted from the ONNX graph (the path of
``pvhdet export format=openvino`` before 2026-12-24) against the IR converted from the
``torch.export`` program (its path now), for one random-weight PVH + Mult & Concat detector fixed
to the Wildtrack rig (``pvhdet.perf.inputs``), fp32, on the CPU.

Why they differ: the ONNX graph writes each ``embedding_bag`` (the lift's bilinear sampling, the
occupancy's, the deformable convolution's) as a gather of every sampled row, a weighted sum and a
scatter (:mod:`pvhdet.models.bags`), which OpenVINO runs as written; from ``torch.export`` each one
is OpenVINO's fused ``EmbeddingBagOffsets``. Both IR files are built outside the timing, run once
each to warm up, then ``--rounds`` times each, interleaved (the order swapped every round) so
drift hits both alike. Reports the medians and minima, the paired difference (ONNX path minus
torch.export path) with its 95 % Student t interval over the rounds (``seed_difference``, paired by round), the two heatmaps' largest
difference from eager torch, and each IR's operation counts for the sampling ops.

Prints a table and writes ``--out`` (JSON, with the machine). Run (the ``export`` extra):
``python benchmarks/openvino_paths.py --scale cpu --rounds 30`` (``--scale paper``: 7 x 720 x 1280).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np
import openvino as ov
import torch
from rich.console import Console
from rich.table import Table

from pvhdet.hardware import describe
from pvhdet.metrics.statistics import seed_difference
from pvhdet.models.fixed_rig import FixedRigDetector, export_model
from pvhdet.perf.cases import fixed_rig_detector
from pvhdet.perf.inputs import make_detector, make_inputs

RESULTS = Path(__file__).parent / "results" / "openvino_paths.json"
PATHS = ("from_onnx", "from_torch_export")
SAMPLING_OPS = ("GatherND", "Gather", "ReduceSum", "ScatterNDUpdate", "EmbeddingBagOffsets")


def build_ir(scale: str, folder: Path) -> tuple[dict[str, Path], FixedRigDetector, list[np.ndarray]]:
    """The detector fixed to the rig, written as IR both ways into ``folder``, and its inputs."""
    net = make_detector(scale, 4, occupancy="pvh", fusion="mult_concat", cache_plans=True, checkpoint_encoder=False)
    x = make_inputs(scale, "cpu")
    detector = fixed_rig_detector(net, x)
    onnx = export_model(detector, folder / "model.onnx", "onnx")
    ov.save_model(ov.convert_model(str(onnx)), str(folder / "from_onnx.xml"), compress_to_fp16=False)
    export_model(detector, folder / "from_torch_export.xml", "openvino")
    return {p: folder / f"{p}.xml" for p in PATHS}, detector, [x.images[0].numpy(), x.silhouettes[0].numpy()]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", default="cpu", choices=["cpu", "paper"])
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--threads", type=int, default=2, help="OpenVINO inference threads")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    core = ov.Core()
    with tempfile.TemporaryDirectory(prefix="pvhdet_ov_paths_") as folder:
        files, detector, inputs = build_ir(args.scale, Path(folder))
        with torch.no_grad():
            eager = detector(*(torch.from_numpy(a) for a in inputs))[0].numpy()
        requests, ops, parity = {}, {}, {}
        for path, file in files.items():
            model = core.read_model(str(file))
            counts = Counter(op.get_type_name() for op in model.get_ops())
            ops[path] = {name: counts[name] for name in SAMPLING_OPS}
            compiled = core.compile_model(model, "CPU", {"INFERENCE_PRECISION_HINT": "f32", "INFERENCE_NUM_THREADS": args.threads})
            requests[path] = compiled.create_infer_request()
            center = requests[path].infer(inputs, share_inputs=True)[0]  # the warm-up call
            parity[path] = float(np.abs(center - eager).max())
    times = {path: [] for path in PATHS}
    for r in range(args.rounds):
        for path in PATHS if r % 2 == 0 else PATHS[::-1]:
            t = time.perf_counter()
            requests[path].infer(inputs, share_inputs=True)
            times[path].append(time.perf_counter() - t)
        print(f"round {r + 1}/{args.rounds}: " + ", ".join(f"{p} {times[p][-1] * 1e3:.1f} ms" for p in PATHS), flush=True)
    paired = seed_difference(*({str(r): t for r, t in enumerate(times[p])} for p in PATHS))  # from_onnx - from_torch_export, by round
    rows = {p: {"median_s": statistics.median(times[p]), "min_s": min(times[p]), "times_s": times[p], "sampling_ops": ops[p],
                "max_abs_center_vs_eager": parity[p]} for p in PATHS}  # fmt: skip
    result = {
        "machine": {**describe("cpu"), "threads": args.threads, "load_average": list(os.getloadavg())},
        "scale": args.scale,
        "rounds": args.rounds,
        "paths": rows,
        "paired_difference_s": {"meaning": "from_onnx minus from_torch_export, paired by round (Student t, 95 %)", **paired},
    }
    table = Table(title=f"OpenVINO IR two ways, {args.scale} scale, {args.rounds} interleaved rounds, fp32, {args.threads} threads")
    for column in ("IR", "median ms", "min ms", "|center - eager|", *SAMPLING_OPS):
        table.add_column(column)
    for p, row in rows.items():
        table.add_row(
            p, f"{row['median_s'] * 1e3:.1f}", f"{row['min_s'] * 1e3:.1f}", f"{row['max_abs_center_vs_eager']:.1e}", *map(str, ops[p].values())
        )
    console = Console(width=150)
    console.print(table)
    d, lo, hi = (paired[k] * 1e3 for k in ("difference", "ci_low", "ci_high"))
    console.print(f"paired (from_onnx - from_torch_export): {d:+.1f} ms, 95 % t interval [{lo:+.1f}, {hi:+.1f}]; machine: {result['machine']['cpu']}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
