"""The detector's inference, stage by stage, against each stage's floor.

Each stage of :class:`~pvhdet.models.MultiviewDetector`'s forward (encoder, plan, lift, occupancy,
fusion + Z compression, decoder, heads, decoding) is timed on its own, on the intermediate
tensors of one frame at a scale, and measured for its work: FLOPs (``torch.utils.flop_counter``:
matmuls and convolutions) and bytes (every tensor each aten op reads and writes, so memory
traffic without any fusion or cache reuse). Its floor is the larger of FLOPs / the machine's
matmul rate in the stage's dtype and bytes / its memory bandwidth (:mod:`.machine`): the time
the stage could not beat on this machine, so ``time / floor`` says which stage is far from its
limit. The plan is built without the cache (a cached plan costs nothing).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import torch
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils.flop_counter import FlopCounterMode

from pvhdet.models.decode import decode_bev
from pvhdet.perf.inputs import make_detector, make_inputs

STAGES = ("encoder", "plan", "lift", "occupancy", "fusion_bev", "decoder", "heads", "decoding")


class ByteCounter(TorchDispatchMode):
    """Counts the bytes of every tensor each aten op takes and returns (each storage once per op)."""

    def __init__(self) -> None:
        super().__init__()
        self.bytes = 0

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        out = func(*args, **(kwargs or {}))
        seen = set()
        for t in torch.utils._pytree.tree_leaves((args, kwargs, out)):
            if isinstance(t, torch.Tensor) and t.untyped_storage().data_ptr() not in seen:
                seen.add(t.untyped_storage().data_ptr())
                self.bytes += t.numel() * t.element_size()
        return out


def stage_callables(scale: str, nz: int, device: str) -> dict[str, Callable[[], object]]:
    """One callable per stage of the PVH + mult_concat detector in eval mode, each on the stored
    output of the stage before it."""
    x = make_inputs(scale, device)
    net = make_detector(scale, nz, cache_plans=False).to(device).eval()
    batch = x.batch()
    with torch.inference_mode():
        feat = net.encoder(batch["images"].flatten(0, 1))
        plan_args = (x.pix_T_world, x.depth_sign, x.image, tuple(feat.shape[-2:]))
        plan = net.lifter.plan(*plan_args)
        volume = net.lifter(feat, plan)
        occupancy = net.occupancy(x.silhouettes, plan)
        bev = net.z_compressor(net.fusion(volume, occupancy))
        decoded = net.decoder(bev)
        out = net.heads.forward_bev(decoded)
    return {
        "encoder": lambda: net.encoder(batch["images"].flatten(0, 1)),
        "plan": lambda: net.lifter.plan(*plan_args),
        "lift": lambda: net.lifter(feat, plan),
        "occupancy": lambda: net.occupancy(x.silhouettes, plan),
        "fusion_bev": lambda: net.z_compressor(net.fusion(volume, occupancy)),
        "decoder": lambda: net.decoder(bev),
        "heads": lambda: (net.heads.forward_bev(decoded), net.heads.forward_image(feat)),
        "decoding": lambda: decode_bev(out["center"].float(), out["offset"].float(), x.bev),
    }


def stage_breakdown(scale: str, nz: int, precision: str, device: str, rates: dict[str, float], repeats: int = 3) -> list[dict]:
    """Median time, FLOPs, bytes and floor of every stage at ``scale`` in ``precision`` (fp32 | bf16)."""
    autocast = torch.autocast(device.split(":")[0], dtype=torch.bfloat16, enabled=precision == "bf16")
    matmul_rate = rates[f"matmul_{precision}_gflops"] * 1e9
    rows = []
    with torch.inference_mode(), autocast:
        for name, fn in stage_callables(scale, nz, device).items():
            with FlopCounterMode(display=False) as flops, ByteCounter() as traffic:
                fn()
            times = []
            for _ in range(repeats + 1):
                t = time.perf_counter()
                fn()
                if device.startswith("cuda"):
                    torch.cuda.synchronize(device)
                times.append(time.perf_counter() - t)
            median = statistics.median(times[1:])
            floor_compute, floor_memory = flops.get_total_flops() / matmul_rate, traffic.bytes / (rates["memory_gbps"] * 1e9)
            floor = max(floor_compute, floor_memory)
            rows.append(
                {
                    "stage": name,
                    "scale": scale,
                    "nz": nz,
                    "precision": precision,
                    "median_s": median,
                    "gflops": flops.get_total_flops() / 1e9,
                    "gbytes": traffic.bytes / 1e9,
                    "floor_s": floor,
                    "bound": "compute" if floor_compute >= floor_memory else "memory",
                    "time_over_floor": median / floor if floor > 0 else float("inf"),
                }
            )
    return rows
