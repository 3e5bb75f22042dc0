"""``pvhdet bench``: speed and memory of the lift, the occupancy volume, the detector (inference and
a training step) and rendering, and the detector's stages against their floors; a table on
stdout and JSON (``out=...``, default ``benchmarks/results/<host>.json``).

``device=cuda`` runs the GPU set (paper-scale inference and a training step in bf16 and fp32);
``cases=[...]``, ``scales=[...]``, ``nz=[...]``, ``stages=[...]`` choose what runs. Where bf16 is
emulated (a CPU without AMX or AVX512-BF16) the bf16 cases and stage rows are left out, with a
message. The JSON's ``machine`` names the CPU model, its capability (AVX2, AVX512, AMX, ...), its
cores and whether bf16 is native.
"""

from __future__ import annotations

import importlib.util
import json
import platform
from pathlib import Path

import torch
from omegaconf import DictConfig

from pvhdet.errors import ConfigError
from pvhdet.hardware import bf16_native, describe, machine_line
from pvhdet.perf.cases import lift_agreement
from pvhdet.perf.machine import measured_rates
from pvhdet.perf.runner import ratios, run_case
from pvhdet.perf.stages import stage_breakdown

CPU_CASES = [
    "lift_naive", "lift_plan", "lift_ours", "lift_ours_cached", "occupancy_vh", "occupancy_pvh",
    "trunk_resnet18", "forward_baseline", "forward_pvh", "forward_pvh_bf16", "forward_pvh_onnx", "forward_pvh_openvino",
    "forward_pvh_openvino_bf16", "train_baseline", "train_pvh", "train_pvh_bf16", "render",
]  # fmt: skip
GPU_CASES = ["forward_pvh", "forward_pvh_bf16", "train_pvh_bf16", "train_pvh_bf16_ckpt"]


def choose(value, cpu_default, gpu_default, device: str) -> list:
    return list(value) if value != "auto" else gpu_default if device.startswith("cuda") else cpu_default


def main(cfg: DictConfig) -> dict:
    device = cfg.device
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise ConfigError("bench device=cuda but no CUDA device is available")
    torch.set_num_threads(cfg.threads)
    cases = choose(cfg.cases, CPU_CASES, GPU_CASES, device)
    stage_precisions = list(cfg.stage_precisions)
    native = bf16_native(device)
    if not native and (any("_bf16" in c for c in cases) or "bf16" in stage_precisions):
        print(f"bf16 is emulated on {machine_line(device)} (about 100x slower than fp32): the bf16 cases and stage rows are left out")
        cases = [c for c in cases if "_bf16" not in c]
        stage_precisions = [p for p in stage_precisions if p != "bf16"]
    for runtime, tag in (("onnxruntime", "_onnx"), ("openvino", "_openvino")):
        if importlib.util.find_spec(runtime) is None and any(tag in c for c in cases):
            print(f"{runtime} is not installed (pip install -e '.[export]'): the {tag} cases are left out")
            cases = [c for c in cases if tag not in c]
    scales = choose(cfg.scales, ["cpu", "paper"], ["paper"], device)
    rows = []
    jobs = [(name, scale, nz) for scale in scales for nz in cfg.nz for name in cases if name != "render"]
    jobs += [("render", "cpu", 0)] if "render" in cases else []  # independent of scale and Z
    for name, scale, nz in jobs:
        rows.append(run_case(name, scale, nz, cfg.repeats, cfg.threads, device))
        r = rows[-1]
        spread = f"[{r['p10_s'] * 1e3:.1f}, {r['p90_s'] * 1e3:.1f}]"
        print(f"{scale:>6} Z={nz} {name:<22} {r['median_s'] * 1e3:9.1f} ms  {spread}  +{r['peak_extra_mb']:.0f} MB", flush=True)
        if name.startswith("forward_"):
            print(f"{'':>6} {'':>3} {'':<22} {1 / r['median_s']:9.2f} frames/s (one frame of 7 views each)")
    compared = ratios(rows)
    for q in compared:
        if q["case"] == "lift_ours":
            q.update(lift_agreement(q["scale"], q["nz"]))
    print("\nratios (lift: reference time / ours; others: case / reference)")
    for q in compared:
        agree = ""
        if "max_abs_difference" in q:
            agree = f"   vs exact (float64): ours {q['max_abs_difference']:.1e}, naive fp32 {q['naive_fp32_max_abs_difference']:.1e}"
        print(f"{q['scale']:>6} Z={q['nz']} {q['meaning']:<52} time {q['time_ratio']:6.2f}   memory {q['memory_ratio']:6.3f}{agree}")
    rates = measured_rates(device, bf16=native)
    bf16_rate = f"{rates['matmul_bf16_gflops']:.0f} GFLOP/s bf16" if native else "bf16 emulated (not measured)"
    print(
        f"\nmachine: {machine_line(device)}: {rates['matmul_fp32_gflops']:.0f} GFLOP/s fp32 matmul, {bf16_rate}, {rates['memory_gbps']:.1f} GB/s memory"
    )
    stages = []
    for scale in cfg.stages:
        for precision in stage_precisions:
            stages += stage_breakdown(scale, cfg.nz[0], precision, device, rates, cfg.repeats)
            print(f"\nstages: {scale} scale, Z={cfg.nz[0]}, {precision} (floor = max(FLOPs / matmul rate, bytes / bandwidth))")
            print(f"{'stage':<11} {'time ms':>9} {'GFLOP':>8} {'GB':>7} {'floor ms':>9} {'bound':>8} {'x floor':>8}")
            for s in stages[-8:]:
                print(
                    f"{s['stage']:<11} {s['median_s'] * 1e3:9.1f} {s['gflops']:8.1f} {s['gbytes']:7.2f} {s['floor_s'] * 1e3:9.1f} {s['bound']:>8} {s['time_over_floor']:8.1f}"
                )
            print(f"{'total':<11} {sum(s['median_s'] for s in stages[-8:]) * 1e3:9.1f}")
    result = {"machine": describe(device) | {"rates": rates}, "rows": rows, "ratios": compared, "stages": stages}
    out = Path(cfg.out) if cfg.get("out") else Path("benchmarks/results") / f"{platform.node() or 'host'}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2))
    print(f"\nJSON: {out}")
    return result
