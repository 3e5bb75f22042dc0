"""Run a case in a fresh process (its peak memory is its own): inputs are built, the case runs once
to warm up (plan caches, allocator pools, torch.compile), then ``repeats`` times. Reports the
median and 10-90 % spread of the wall time and the peak memory the case added on top of its
inputs: resident memory on a CPU, ``torch.cuda.max_memory_allocated`` on a GPU."""

from __future__ import annotations

import multiprocessing as mp
import resource
import statistics
import time
from queue import Empty

import numpy as np
import torch

from pvhdet.perf.cases import case_fn

RATIOS = [  # (case, reference, what the ratio means; lift ratios are reference / case)
    ("lift_ours", "lift_naive", "lift speed-up over the naive reference, plan built"),
    ("lift_ours_cached", "lift_naive", "lift speed-up, cached plan (fixed rig)"),
    ("forward_pvh", "forward_baseline", "PVH forward time / baseline forward time"),
    ("forward_pvh_mult_add", "forward_baseline", "PVH (mult_add) forward / baseline forward"),
    ("forward_pvh_bf16", "forward_pvh", "bf16 / fp32 forward time"),
    ("train_pvh_bf16", "train_pvh", "bf16 / fp32 training step time"),
    ("train_pvh_bf16_ckpt", "train_pvh_bf16", "encoder checkpointing / plain training step"),
    ("forward_pvh_compiled", "forward_pvh", "torch.compile / eager forward time"),
    ("forward_pvh_onnx", "forward_pvh", "ONNX Runtime (pvhdet export) / eager forward time"),
    ("forward_pvh_openvino", "forward_pvh", "OpenVINO (pvhdet export) / eager forward time"),
    ("forward_pvh_openvino_bf16", "forward_pvh_bf16", "OpenVINO bf16 / eager bf16 forward time"),
    ("forward_pvh", "trunk_resnet18", "eager PVH forward / bare ResNet-18 layers 1-3"),
    ("forward_pvh_openvino", "trunk_resnet18", "OpenVINO PVH forward / bare ResNet-18 layers 1-3"),
]


def _peak_mb(device: str) -> float:
    if device.startswith("cuda"):
        return torch.cuda.max_memory_allocated(device) / 2**20
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def _worker(name: str, scale: str, nz: int, repeats: int, threads: int, device: str, queue) -> None:
    torch.set_num_threads(threads)
    sync = (lambda: torch.cuda.synchronize(device)) if device.startswith("cuda") else (lambda: None)
    fn = case_fn(name, scale, nz, device)
    if device.startswith("cuda"):
        torch.cuda.reset_peak_memory_stats(device)
    base = 0.0 if device.startswith("cuda") else _peak_mb(device)  # a GPU's inputs count too: what a user allocates
    t = time.perf_counter()
    fn()
    sync()
    warmup = time.perf_counter() - t
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        sync()
        times.append(time.perf_counter() - t)
    queue.put({"times": times, "peak_extra_mb": _peak_mb(device) - base, "warmup_s": warmup})


def run_case(name: str, scale: str, nz: int, repeats: int, threads: int, device: str = "cpu") -> dict:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_worker, args=(name, scale, nz, repeats, threads, device, queue))
    proc.start()
    while True:  # a case that crashes must not leave the runner waiting for its result forever
        try:
            result = queue.get(timeout=5)
            break
        except Empty:
            if not proc.is_alive():
                raise RuntimeError(f"bench case {name} ({scale}, Z={nz}) died with exit code {proc.exitcode}") from None
    proc.join()
    t = sorted(result["times"])
    return {
        "case": name,
        "scale": scale,
        "nz": nz,
        "device": device,
        "median_s": statistics.median(t),
        "p10_s": float(np.percentile(t, 10)),
        "p90_s": float(np.percentile(t, 90)),
        "peak_extra_mb": result["peak_extra_mb"],
        "warmup_s": result["warmup_s"],
        "repeats": repeats,
    }


def ratios(rows: list[dict]) -> list[dict]:
    """Each case of :data:`RATIOS` against its reference measured in the same run."""
    index = {(r["case"], r["scale"], r["nz"]): r for r in rows}
    out = []
    for case, ref, meaning in RATIOS:
        for (name, scale, nz), a in index.items():
            b = index.get((ref, scale, nz))
            if name == case and b:
                time_ratio = b["median_s"] / a["median_s"] if case.startswith("lift") else a["median_s"] / b["median_s"]
                memory_ratio = a["peak_extra_mb"] / max(b["peak_extra_mb"], 1e-9)
                out.append(
                    {
                        "scale": scale,
                        "nz": nz,
                        "case": case,
                        "reference": ref,
                        "meaning": meaning,
                        "time_ratio": time_ratio,
                        "memory_ratio": memory_ratio,
                    }
                )
    return out
