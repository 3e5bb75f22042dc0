"""``pvhdet bench``: speed and memory of the lift, the occupancy volume, the detector and rendering.

Each case runs in a fresh subprocess (so its peak memory is its own): inputs are built, the
case runs once to warm up, then ``repeats`` times; we report the median and the 10-90 %
spread of the wall time, and the peak resident memory the case added on top of its inputs.
Scales: ``cpu`` (the CPU configuration: 7 views, 144 x 256 input, C=64, 60 x 180 BEV) and
``paper`` (7 views, 720 x 1280 input, C=128 features at stride 4, 120 x 360 BEV), Z = 4 and 8.
Ratios compare a case with its reference measured in the same run. Results: a table on stdout
and JSON (``out=...``, default ``benchmarks/results/<host>.json``).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import platform
import resource
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig

SCALES = {
    "cpu": dict(views=7, image=(144, 256), channels=64, bev_cell=0.2),
    "paper": dict(views=7, image=(720, 1280), channels=128, bev_cell=0.1),
}


@dataclass
class Inputs:
    """A batch on the real Wildtrack rig at one scale."""

    feat: torch.Tensor  # V x C x h x w, channels-last memory as the encoder returns it
    K: torch.Tensor  # 1 x V x 3 x 3
    cam_T_world: torch.Tensor  # 1 x V x 3 x 4
    pix_T_world: torch.Tensor  # 1 x V x 3 x 4
    depth_sign: torch.Tensor  # 1 x V
    silhouettes: torch.Tensor  # 1 x V x 1 x H x W
    image: tuple[int, int]
    bev: object


def make_inputs(scale: str, nz: int) -> Inputs:
    from importlib.resources import files

    from pvhdet.data.formats import WILDTRACK, read_camera

    s = SCALES[scale]
    root = files("pvhdet") / "resources" / "wildtrack"
    H, W = s["image"]
    cams = [read_camera(Path(str(root)), WILDTRACK, v).resized(H, W) for v in range(s["views"])]
    g = torch.Generator().manual_seed(0)
    return Inputs(
        feat=torch.randn(s["views"], s["channels"], H // 4, W // 4, generator=g).contiguous(memory_format=torch.channels_last),
        K=torch.tensor(np.stack([c.K for c in cams]), dtype=torch.float32)[None],
        cam_T_world=torch.tensor(np.stack([c.cam_T_world for c in cams]), dtype=torch.float32)[None],
        pix_T_world=torch.tensor(np.stack([c.pix_T_world for c in cams]), dtype=torch.float32)[None],
        depth_sign=torch.ones(1, s["views"]),
        silhouettes=(torch.rand(1, s["views"], 1, H, W, generator=g) > 0.7).float(),
        image=(H, W),
        bev=WILDTRACK.grid.with_cell(s["bev_cell"]),
    )


def render_fn() -> Callable[[], object]:
    """One synthetic frame (7 views of the Wildtrack rig at image_scale 0.25) per call, in memory."""
    from itertools import count

    from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, image_size_for, load_rig

    rig = load_rig("wildtrack")
    renderer = FrameRenderer(build_scene(rig, 400, 0, texel=ground_texel(0.25)), image_size_for(rig.layout.calibration_size, 0.25))
    frames = count()
    return lambda: renderer.render(next(frames) % 400)


def case_fn(name: str, scale: str, nz: int) -> Callable[[], object]:
    """The callable a case times (inputs built here, outside the timing)."""
    if name == "render":
        return render_fn()
    from pvhdet.models.lifter import FeaturePullingLifter
    from pvhdet.models.occupancy import ProbabilisticVisualHull, VisualHull
    from pvhdet.models.plan import build_plan
    from pvhdet.models.reference import naive_lift

    x = make_inputs(scale, nz)
    lifter = FeaturePullingLifter(x.bev, (0.0, 2.0), nz, cache_plans=False)
    feat_size = tuple(x.feat.shape[-2:])
    V = x.feat.shape[0]
    if name == "lift_naive":
        xyz = lifter.voxels.centres()
        return lambda: naive_lift(x.feat[None], x.pix_T_world, x.depth_sign, xyz, x.image)
    if name == "lift_ours":  # plan (projection geometry) + pull
        return lambda: lifter(x.feat, lifter.plan(x.pix_T_world, x.depth_sign, x.image, feat_size))
    plan = build_plan(lifter.voxel_xyz, x.pix_T_world, x.depth_sign, x.image, feat_size, lifter.voxels.shape)
    if name == "lift_ours_cached":  # fixed rig: the plan is reused
        return lambda: lifter(x.feat, plan)
    if name == "occupancy_vh":
        return lambda: VisualHull()(x.silhouettes, plan)
    if name == "occupancy_pvh":
        return lambda: ProbabilisticVisualHull()(x.silhouettes, plan)
    if name.startswith(("forward_", "train_")):
        return detector_fn(name, x, nz, V)
    raise ValueError(f"unknown bench case {name!r}")


def detector_fn(name: str, x: Inputs, nz: int, V: int) -> Callable[[], object]:
    """Full detector forward (inference) or training step: baseline, or PVH with mult_concat
    fusion (``_pvh``) or mult_add (``_pvh_mult_add``: same channels as the baseline); fp32 or
    ``_bf16``; ``_compiled`` with torch.compile."""
    from pvhdet.models import MultiviewDetector
    from pvhdet.models.decoder import ResNetBEVDecoder
    from pvhdet.models.encoder import ResNetEncoder
    from pvhdet.models.fusion import MultAddFusion, MultConcatFusion, NoFusion
    from pvhdet.models.lifter import FeaturePullingLifter
    from pvhdet.models.losses import DetectionLoss
    from pvhdet.models.occupancy import NoOccupancy, ProbabilisticVisualHull

    pvh = "_pvh" in name
    bf16 = "_bf16" in name
    C = x.feat.shape[1]
    net = MultiviewDetector(
        encoder=ResNetEncoder(18, "none", C),
        lifter=FeaturePullingLifter(x.bev, (0.0, 2.0), nz, cache_plans=name.startswith("forward_")),
        occupancy=ProbabilisticVisualHull() if pvh else NoOccupancy(),
        fusion=(MultAddFusion if "_mult_add" in name else MultConcatFusion) if pvh else NoFusion,
        decoder=lambda in_channels: ResNetBEVDecoder(in_channels, C),
        bev_channels=C,
    )
    H, W = x.image
    batch = {
        "images": torch.rand(1, V, 3, H, W),
        "K": x.K,
        "cam_T_world": x.cam_T_world,
        "depth_sign": x.depth_sign,
        "silhouettes": x.silhouettes,
    }
    ctx = (lambda: torch.autocast("cpu", dtype=torch.bfloat16)) if bf16 else torch.enable_grad
    if name.endswith("_compiled"):  # model.compile=true; compilation happens in the warm-up call
        net = torch.compile(net)
    if name.startswith("forward_"):
        net.eval()

        def forward():
            with torch.inference_mode(), ctx():
                return net(batch)

        return forward
    Y, X = x.bev.shape
    batch.update(
        heatmap=torch.zeros(1, 1, Y, X),
        offset=torch.zeros(1, 64, 2),
        offset_index=torch.zeros(1, 64, dtype=torch.long),
        offset_mask=torch.zeros(1, 64, dtype=torch.bool),
        img_center_heatmap=torch.zeros(1, V, 1, H // 4, W // 4),
        img_foot_heatmap=torch.zeros(1, V, 1, H // 4, W // 4),
    )
    loss_fn = DetectionLoss()
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)

    def step():
        with ctx():
            loss = loss_fn(net(batch), batch)["loss"]
        loss.backward()
        opt.step()
        opt.zero_grad(set_to_none=True)

    return step


def lift_agreement(scale: str, nz: int) -> dict:
    """How far the timed lifts (the ``lift_ours`` and ``lift_naive`` callables themselves) are
    from the exact one: the naive reference run in float64 (its float32 run places samples with
    float32 pixel coordinates, ~1e-4 px off at 1280 px, which shows as ~1e-4 differences on
    random features). Reports the largest |ours (fp32) - exact|, the largest |naive fp32 -
    exact|, the largest |exact|, and whether ours is allclose(atol=rtol=1e-5) to it (the target)."""
    from pvhdet.geometry import VoxelGrid
    from pvhdet.models.reference import naive_lift

    x = make_inputs(scale, nz)
    xyz = VoxelGrid(x.bev, (0.0, 2.0), nz).centres().double()
    with torch.no_grad():
        ours, naive = case_fn("lift_ours", scale, nz)().double(), case_fn("lift_naive", scale, nz)().double()
        exact = naive_lift(x.feat[None].double(), x.pix_T_world.double(), x.depth_sign.double(), xyz, x.image)
    return {
        "max_abs_difference": float((ours - exact).abs().max()),
        "naive_fp32_max_abs_difference": float((naive - exact).abs().max()),
        "max_abs_reference": float(exact.abs().max()),
        "allclose_1e-5": bool(torch.allclose(ours, exact, atol=1e-5, rtol=1e-5)),
    }


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def _worker(name: str, scale: str, nz: int, repeats: int, threads: int, queue) -> None:
    torch.set_num_threads(threads)
    fn = case_fn(name, scale, nz)
    base = _peak_rss_mb()
    t = time.perf_counter()
    fn()  # warm-up (also the plan cache, allocator pools, torch.compile)
    warmup = time.perf_counter() - t
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    queue.put({"times": times, "peak_extra_mb": _peak_rss_mb() - base, "warmup_s": warmup})


def run_case(name: str, scale: str, nz: int, repeats: int, threads: int) -> dict:
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_worker, args=(name, scale, nz, repeats, threads, queue))
    proc.start()
    result = queue.get()
    proc.join()
    t = sorted(result["times"])
    return {
        "case": name,
        "scale": scale,
        "nz": nz,
        "median_s": statistics.median(t),
        "p10_s": float(np.percentile(t, 10)),
        "p90_s": float(np.percentile(t, 90)),
        "peak_extra_mb": result["peak_extra_mb"],
        "warmup_s": result["warmup_s"],
        "repeats": repeats,
    }


RATIOS = [  # (case, reference, what the ratio means)
    ("lift_ours", "lift_naive", "lift speed-up over the naive reference"),
    ("lift_ours_cached", "lift_naive", "lift speed-up, cached plan (fixed rig)"),
    ("forward_pvh", "forward_baseline", "PVH forward time / baseline forward time"),
    ("forward_pvh_mult_add", "forward_baseline", "PVH (mult_add) forward / baseline forward"),
    ("forward_pvh_bf16", "forward_pvh", "bf16 / fp32 forward time"),
    ("train_pvh_bf16", "train_pvh", "bf16 / fp32 training step time"),
    ("forward_pvh_compiled", "forward_pvh", "torch.compile / eager forward time"),
]


def machine() -> dict:
    return {
        "host": platform.node(),
        "cpu": platform.processor() or platform.machine(),
        "cores": mp.cpu_count(),
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "cuda": torch.cuda.is_available(),
    }


def main(cfg: DictConfig) -> dict:
    rows = []
    jobs = [(name, scale, nz) for scale in cfg.scales for nz in cfg.nz for name in cfg.cases if name != "render"]
    jobs += [("render", "cpu", 0)] if "render" in cfg.cases else []  # independent of scale and Z
    for name, scale, nz in jobs:
        rows.append(run_case(name, scale, nz, cfg.repeats, cfg.threads))
        r = rows[-1]
        print(
            f"{scale:>6} Z={nz} {name:<18} {r['median_s'] * 1e3:9.1f} ms  [{r['p10_s'] * 1e3:.1f}, {r['p90_s'] * 1e3:.1f}]  +{r['peak_extra_mb']:.0f} MB",
            flush=True,
        )
    if "render" in cfg.cases:
        r = rows[-1]
        print(f"synthetic rendering: {1 / r['median_s']:.1f} frames/s = {7 / r['median_s']:.0f} images/s (7 views, 270 x 480, 1 process)")
    ratios = []
    index = {(r["case"], r["scale"], r["nz"]): r for r in rows}
    for case, ref, meaning in RATIOS:
        for scale in cfg.scales:
            for nz in cfg.nz:
                a, b = index.get((case, scale, nz)), index.get((ref, scale, nz))
                if a and b:
                    ratios.append(
                        {
                            "scale": scale,
                            "nz": nz,
                            "case": case,
                            "reference": ref,
                            "meaning": meaning,
                            "time_ratio": b["median_s"] / a["median_s"] if case.startswith("lift") else a["median_s"] / b["median_s"],
                            "memory_ratio": a["peak_extra_mb"] / max(b["peak_extra_mb"], 1e-9),
                        }
                    )
                    if case == "lift_ours":
                        ratios[-1].update(lift_agreement(scale, nz))
    print("\nratios (lift: reference time / ours; others: case / reference)")
    for q in ratios:
        agree = ""
        if "max_abs_difference" in q:
            agree = (
                f"   vs exact (float64): ours {q['max_abs_difference']:.1e}, naive fp32 {q['naive_fp32_max_abs_difference']:.1e}"
                f" (|exact| <= {q['max_abs_reference']:.1f}; ours allclose 1e-5: {q['allclose_1e-5']})"
            )
        print(f"{q['scale']:>6} Z={q['nz']} {q['meaning']:<45} time {q['time_ratio']:6.2f}   memory {q['memory_ratio']:6.3f}{agree}")
    result = {"machine": machine(), "rows": rows, "ratios": ratios}
    out = Path(cfg.out) if cfg.get("out") else Path("benchmarks/results") / f"{platform.node() or 'host'}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2))
    print(f"\nJSON: {out}")
    return result
