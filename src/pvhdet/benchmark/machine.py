"""The machine a benchmark ran on, and its measured peak rates: dense matmul throughput per dtype
and memory bandwidth (the denominators of the stages' floors)."""

from __future__ import annotations

import multiprocessing as mp
import platform
import time

import torch


def describe(device: str) -> dict:
    info = {
        "host": platform.node(),
        "cpu": platform.processor() or platform.machine(),
        "cores": mp.cpu_count(),
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "device": device,
    }
    if device.startswith("cuda"):
        info["gpu"] = torch.cuda.get_device_name(device)
    return info


def _sync(device: str) -> None:
    if device.startswith("cuda"):
        torch.cuda.synchronize(device)


def _best_time(fn, device: str, repeats: int = 5) -> float:
    fn()
    _sync(device)
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        _sync(device)
        best = min(best, time.perf_counter() - t)
    return best


def measured_rates(device: str = "cpu") -> dict[str, float]:
    """``matmul_<dtype>_gflops``: a square matmul's rate (n = 2048 on a CPU, 8192 on a GPU), for
    float32 and bfloat16; ``memory_gbps``: bytes read + written per second by a 256 MB copy."""
    n = 8192 if device.startswith("cuda") else 2048
    rates = {}
    for name, dtype in (("fp32", torch.float32), ("bf16", torch.bfloat16)):
        a = torch.randn(n, n, device=device, dtype=dtype)
        b = torch.randn(n, n, device=device, dtype=dtype)
        rates[f"matmul_{name}_gflops"] = 2 * n**3 / _best_time(lambda a=a, b=b: a @ b, device) / 1e9
    src = torch.empty(64 * 2**20, device=device)  # 256 MB of float32
    dst = torch.empty_like(src)
    rates["memory_gbps"] = 2 * src.numel() * 4 / _best_time(lambda: dst.copy_(src), device) / 1e9
    return rates
