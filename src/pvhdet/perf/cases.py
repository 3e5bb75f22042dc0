"""The timed cases: what each one builds (outside the timing) and the callable that is timed.

Names: ``lift_naive`` (the simple_bev-style reference), ``lift_ours`` (plan + pull), ``lift_plan``
(the plan alone), ``lift_ours_cached`` (pull with a fixed rig's plan), ``occupancy_vh`` /
``occupancy_pvh``; ``forward_*`` (inference with a cached plan) and ``train_*`` (one training
step) of the detector: ``_baseline`` (no occupancy), ``_pvh`` (PVH + mult_concat) or
``_pvh_mult_add``, ``_bf16`` (autocast), ``_ckpt`` (encoder activation checkpointing),
``_compiled`` (torch.compile, compiled in the warm-up call), ``_onnx`` (exported, run by
onnxruntime) or ``_openvino`` (exported, run by OpenVINO's CPU plugin in fp32, or with
``_openvino_bf16`` in bf16; both need the ``export`` extra); ``trunk_resnet18`` (torchvision's
bare ResNet-18 stem and layers 1-3 on the same images, fp32: the floor the forward is held to);
``render`` (one synthetic frame).
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from itertools import count
from pathlib import Path

import torch
import torchvision

from pvhdet.geometry import VoxelGrid
from pvhdet.models.fixed_rig import EXPORT_SUFFIX, FixedRigDetector, export_model, load_exported
from pvhdet.models.losses import DetectionLoss
from pvhdet.models.naive_lift import naive_lift
from pvhdet.models.occupancy import ProbabilisticVisualHull, VisualHull
from pvhdet.models.plan import build_plan, full_content
from pvhdet.perf.inputs import make_detector, make_inputs
from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, image_size_for, load_rig


def render_fn() -> Callable[[], object]:
    """One synthetic frame (7 views of the Wildtrack rig at image_scale 0.25) per call, in memory."""
    rig = load_rig("wildtrack")
    renderer = FrameRenderer(build_scene(rig, 400, 0, texel=ground_texel(0.25)), image_size_for(rig.layout.calibration_size, 0.25))
    frames = count()
    return lambda: renderer.render(next(frames) % 400)


def case_fn(name: str, scale: str, nz: int, device: str = "cpu") -> Callable[[], object]:
    """The callable a case times (inputs built here, outside the timing)."""
    if name == "render":
        return render_fn()
    if name.startswith(("forward_", "train_")):
        return detector_fn(name, scale, nz, device)
    if name == "trunk_resnet18":
        return trunk_fn(scale, device)
    x = make_inputs(scale, device)
    voxels = VoxelGrid(x.bev, (0.0, 2.0), nz)
    xyz = voxels.centres(device=device).reshape(-1, 3)
    feat_size = tuple(x.feat.shape[-2:])
    make_plan = lambda: build_plan(xyz, x.pix_T_world, x.depth_sign, x.image, feat_size, voxels.shape)
    if name == "lift_naive":
        centres = voxels.centres(device=device)
        return lambda: naive_lift(x.feat[None], x.pix_T_world, x.depth_sign, centres, x.image)
    if name == "lift_plan":
        return make_plan
    lift = lambda plan: plan.sample(x.feat.permute(0, 2, 3, 1).reshape(-1, x.feat.shape[1]), mean=True)
    if name == "lift_ours":
        return lambda: lift(make_plan())
    plan = make_plan()
    if name == "lift_ours_cached":
        return lambda: lift(plan)
    if name in ("occupancy_vh", "occupancy_pvh"):
        hull = VisualHull() if name == "occupancy_vh" else ProbabilisticVisualHull()
        return lambda: hull(x.silhouettes, plan)
    raise ValueError(f"unknown bench case {name!r}")


def detector_fn(name: str, scale: str, nz: int, device: str) -> Callable[[], object]:
    """The detector's inference (``forward_``, cached plan) or one training step (``train_``,
    Adam, the plan built each step as augmentation changes the cameras)."""
    pvh = "_pvh" in name
    fusion = "mult_add" if "_mult_add" in name else "mult_concat"
    net = make_detector(
        scale,
        nz,
        occupancy="pvh" if pvh else "none",
        fusion=fusion if pvh else "none",
        cache_plans=name.startswith("forward_"),
        checkpoint_encoder="_ckpt" in name,
    ).to(device)
    x = make_inputs(scale, device)
    autocast = lambda: torch.autocast(device.split(":")[0], dtype=torch.bfloat16, enabled="_bf16" in name)
    if name.endswith("_compiled"):  # model.compile=true; compilation happens in the warm-up call
        net = torch.compile(net)
    if name.endswith("_onnx"):
        return exported_fn(net, x, "onnx")
    if "_openvino" in name:
        return exported_fn(net, x, "openvino", precision="bf16" if name.endswith("_bf16") else "fp32")
    if name.startswith("forward_"):
        net.eval()
        batch = x.batch()

        def forward():
            with torch.inference_mode(), autocast():
                return net(batch, image_heads=False)  # what detection computes (predict, video)

        return forward
    batch = x.batch(targets=True)
    loss_fn = DetectionLoss()
    opt = torch.optim.Adam(net.parameters(), lr=1e-4)

    def step():
        with autocast():
            loss = loss_fn(net(batch), batch)["loss"]
        loss.backward()
        opt.step()
        opt.zero_grad(set_to_none=True)

    return step


def trunk_fn(scale: str, device: str) -> Callable[[], object]:
    """torchvision's ResNet-18 stem and layers 1-3 (random weights), eager fp32 inference on the
    scale's V images: the convolutions every ResNet-18 multi-view detector pays for at least."""
    r = torchvision.models.resnet18(weights=None)
    trunk = torch.nn.Sequential(r.conv1, r.bn1, r.relu, r.maxpool, r.layer1, r.layer2, r.layer3).to(device).eval()
    images = make_inputs(scale, device).images[0]  # V x 3 x H x W

    def forward():
        with torch.inference_mode():
            return trunk(images)

    return forward


def fixed_rig_detector(net, x) -> FixedRigDetector:
    """``net`` on the CPU fixed to the rig of the bench inputs ``x`` (their first sample's cameras,
    whole images), in eval mode: what ``pvhdet export`` writes."""
    content = full_content(1, x.K.shape[1], x.image)[0].float()
    return FixedRigDetector(net.cpu(), x.K[0].cpu(), x.cam_T_world[0].cpu(), x.depth_sign[0].cpu(), content, x.image).eval()


def exported_fn(net, x, fmt: str, precision: str = "fp32") -> Callable[[], object]:
    """The detector fixed to the rig, exported as ``pvhdet export format=<fmt>`` does (outside the
    timing) and run by that runtime on the CPU (onnxruntime fp32; OpenVINO in ``precision``)."""
    detector = fixed_rig_detector(net, x)
    path = Path(tempfile.mkdtemp(prefix="pvhdet_bench_")) / f"detector{EXPORT_SUFFIX[fmt]}"
    run = load_exported(export_model(detector, path, fmt), threads=torch.get_num_threads(), precision=precision)
    images, silhouettes = x.images[0].cpu().numpy(), x.silhouettes[0].cpu().numpy()
    return lambda: run(images, silhouettes)


def lift_agreement(scale: str, nz: int) -> dict:
    """How far the timed lifts (the ``lift_ours`` and ``lift_naive`` callables themselves) are
    from the exact one: the naive reference run in float64 (its float32 run places samples with
    float32 pixel coordinates, ~1e-4 px off at 1280 px, which shows as ~1e-4 differences on
    random features). Reports the largest |ours (fp32) - exact|, the largest |naive fp32 -
    exact|, the largest |exact|, and whether ours is allclose(atol=rtol=1e-5) to it (the target)."""
    x = make_inputs(scale)
    xyz = VoxelGrid(x.bev, (0.0, 2.0), nz).centres().double()
    with torch.no_grad():
        Z, Y, X = nz, *x.bev.shape
        ours = case_fn("lift_ours", scale, nz)().reshape(Z, Y, X, -1).permute(3, 0, 1, 2)[None].double()
        naive = case_fn("lift_naive", scale, nz)().double()
        exact = naive_lift(x.feat[None].double(), x.pix_T_world.double(), x.depth_sign.double(), xyz, x.image)
    return {
        "max_abs_difference": float((ours - exact).abs().max()),
        "naive_fp32_max_abs_difference": float((naive - exact).abs().max()),
        "max_abs_reference": float(exact.abs().max()),
        "allclose_1e-5": bool(torch.allclose(ours, exact, atol=1e-5, rtol=1e-5)),
    }
