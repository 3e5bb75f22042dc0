"""The measured peak rates of the machine a benchmark runs on: dense matmul throughput per dtype
and memory bandwidth (the denominators of the stages' floors). What the machine is:
:func:`pvhdet.hardware.describe`."""

from __future__ import annotations

import time

import torch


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


def measured_rates(device: str = "cpu", bf16: bool = True) -> dict[str, float]:
    """``matmul_<dtype>_gflops``: a square matmul's rate (n = 2048 on a CPU, 8192 on a GPU), for
    float32 and (``bf16=True``) bfloat16; ``memory_gbps``: bytes read + written per second by a
    256 MB copy. Leave bf16 out where it is emulated: one such matmul takes half a minute."""
    n = 8192 if device.startswith("cuda") else 2048
    rates = {}
    dtypes = (("fp32", torch.float32), ("bf16", torch.bfloat16)) if bf16 else (("fp32", torch.float32),)
    for name, dtype in dtypes:
        a = torch.randn(n, n, device=device, dtype=dtype)
        b = torch.randn(n, n, device=device, dtype=dtype)
        rates[f"matmul_{name}_gflops"] = 2 * n**3 / _best_time(lambda a=a, b=b: a @ b, device) / 1e9
    src = torch.empty(64 * 2**20, device=device)  # 256 MB of float32
    dst = torch.empty_like(src)
    rates["memory_gbps"] = 2 * src.numel() * 4 / _best_time(lambda: dst.copy_(src), device) / 1e9
    return rates
