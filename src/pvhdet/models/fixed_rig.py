"""A detector for one fixed rig: its cameras' sampling plan computed once and kept as buffers.

A deployed rig does not move, so the plan (which voxel samples which feature pixels, with which
weights: :mod:`.plan`) is a constant of the model, and the model's inputs are the images alone
(and silhouettes, when it builds an occupancy volume). This is the form ``pvhdet export`` writes:
no camera math, no plan building and no data-dependent shapes are left in the graph
(:func:`export_model`, :func:`load_exported`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields
from pathlib import Path

import numpy as np
import torch
from torch import nn

from pvhdet.models.detector import MultiviewDetector
from pvhdet.models.plan import SamplingPlan

PLAN_TENSORS = tuple(f.name for f in fields(SamplingPlan) if f.type in ("torch.Tensor", torch.Tensor))


class FixedRigDetector(nn.Module):
    """``net`` on one rig: ``forward(images V x 3 x H x W[, silhouettes V x 1 x H x W])`` ->
    ``(center 1 x 1 x Y x X logits, offset 1 x 2 x Y x X)``, images in [0, 1] RGB at the network
    input size and silhouettes in [0, 1], as :mod:`pvhdet.data.dataset` makes them.

    ``K`` V x 3 x 3, ``cam_T_world`` V x 3 x 4, ``depth_sign`` V and ``content`` V x 4 are the
    cameras of the network input (after resizing to ``image_size``), as in a batch."""

    def __init__(self, net: MultiviewDetector, K: torch.Tensor, cam_T_world: torch.Tensor, depth_sign: torch.Tensor, content: torch.Tensor,
                 image_size: tuple[int, int]) -> None:  # fmt: skip
        super().__init__()
        self.net = net
        self.views = K.shape[0]
        self.image_size = tuple(image_size)
        with torch.no_grad():
            feat_size = tuple(net.encoder(torch.zeros(1, 3, *image_size)).shape[-2:])
        batch = {"images": torch.zeros(1, self.views, 3, *image_size), "K": K[None], "cam_T_world": cam_T_world[None],
                 "depth_sign": depth_sign[None], "content": content[None]}  # fmt: skip
        plan = net.plan(batch, feat_size)
        for name in PLAN_TENSORS:
            self.register_buffer(f"plan_{name}", getattr(plan, name))
        self.plan_shape = {"batch": plan.batch, "views": plan.views, "volume": plan.volume, "feat_size": plan.feat_size}

    @property
    def needs_silhouettes(self) -> bool:
        return self.net.needs_silhouettes

    def plan(self) -> SamplingPlan:
        return SamplingPlan(**{name: getattr(self, f"plan_{name}") for name in PLAN_TENSORS}, **self.plan_shape)

    def forward(self, images: torch.Tensor, silhouettes: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        feat = self.net.encoder(images)  # V x C x h x w
        out = self.net.forward_planned(feat, None if silhouettes is None else silhouettes[None], self.plan(), image_heads=False)
        return out["center"], out["offset"]


# --------------------------------------------------------------------------------------------
# Deployable files: ONNX (onnxruntime), OpenVINO IR (the torch.export program converted: .xml +
# .bin) or a torch.export program (.pt2)

EXPORT_SUFFIX = {"onnx": ".onnx", "openvino": ".xml", "torch": ".pt2"}
Runner = Callable[..., tuple[np.ndarray, np.ndarray]]  # (images[, silhouettes]) as numpy -> (center, offset)


def example_inputs(detector: FixedRigDetector, seed: int = 0) -> tuple[torch.Tensor, ...]:
    """Random inputs of the rig's shapes: images in [0, 1] and, when used, binary silhouettes."""
    g = torch.Generator().manual_seed(seed)
    images = torch.rand(detector.views, 3, *detector.image_size, generator=g)
    if not detector.needs_silhouettes:
        return (images,)
    return images, (torch.rand(detector.views, 1, *detector.image_size, generator=g) > 0.7).float()


def export_model(detector: FixedRigDetector, path: Path, fmt: str) -> Path:
    """Write ``detector`` (eval mode) to ``path`` as ``fmt`` ("onnx", "openvino" or "torch"): a graph
    with the inputs ``images`` (and ``silhouettes``) and the outputs ``center`` and ``offset``. An
    op the exporter cannot handle raises its error, which names the op. OpenVINO converts the
    ``torch.export`` program (not the ONNX graph, whose bilinear sampling is a gather and a
    reduction: :mod:`.bags`) and keeps its weights in fp32 (``path`` and ``path.with_suffix(".bin")``)."""
    if fmt not in EXPORT_SUFFIX:
        raise ValueError(f"export format must be one of {sorted(EXPORT_SUFFIX)}, got {fmt!r}")
    detector = detector.eval()
    inputs = example_inputs(detector)
    names = ["images", "silhouettes"][: len(inputs)]
    with torch.no_grad():
        if fmt == "onnx":
            torch.onnx.export(detector, inputs, str(path), dynamo=True, external_data=False, input_names=names, output_names=["center", "offset"])
            return Path(path)
        program = torch.export.export(detector, inputs)
    if fmt == "torch":
        torch.export.save(program, str(path))
        return Path(path)
    import openvino as ov  # the optional `export` extra

    model = ov.convert_model(program)
    for port, name in zip([*model.inputs, *model.outputs], [*names, "center", "offset"], strict=True):
        port.get_tensor().set_names({name})
    ov.save_model(model, str(path), compress_to_fp16=False)  # fp32 weights, as trained
    return Path(path)


def load_exported(path: Path, threads: int | None = None, precision: str = "fp32") -> Runner:
    """A callable running an exported file on the CPU: numpy float32 inputs -> numpy outputs
    (onnxruntime for ``.onnx``, OpenVINO's CPU plugin for ``.xml``, ``torch.export.load`` for
    ``.pt2``). ``precision`` is OpenVINO's inference precision: "fp32" (the parity check's), or
    "bf16" where the CPU has it natively (OpenVINO's own default there); the others run fp32."""
    path = Path(path)
    if path.suffix == ".xml":
        import openvino as ov  # the optional `export` extra

        config = {"INFERENCE_PRECISION_HINT": {"fp32": "f32", "bf16": "bf16"}[precision]}
        if threads:
            config["INFERENCE_NUM_THREADS"] = threads
        compiled = ov.Core().compile_model(str(path), "CPU", config)
        request = compiled.create_infer_request()
        return lambda *inputs: tuple(request.infer(list(inputs), share_inputs=True).to_tuple())
    if path.suffix == ".onnx":
        import onnxruntime as ort  # the optional `export` extra

        options = ort.SessionOptions()
        options.log_severity_level = 3  # errors only (not the optimiser's notes on unused constants)
        if threads:
            options.intra_op_num_threads = threads
        session = ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])
        names = [i.name for i in session.get_inputs()]
        return lambda *inputs: tuple(session.run(None, dict(zip(names, inputs))))
    program = torch.export.load(str(path)).module()

    def run(*inputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with torch.no_grad():
            center, offset = program(*(torch.from_numpy(x) for x in inputs))
        return center.numpy(), offset.numpy()

    return run


RUNTIMES = ("eager", *EXPORT_SUFFIX)


def deployed(detector: FixedRigDetector, runtime: str, folder: Path) -> Callable[..., tuple[torch.Tensor, torch.Tensor]]:
    """``detector``'s forward as ``runtime`` runs it: ``"eager"`` (the module itself), or the file
    ``pvhdet export format=<runtime>`` writes, exported into ``folder`` now (a minute or so) and run
    by its runtime in fp32 with torch's thread count. Same contract as the module: tensors in,
    ``(center, offset)`` tensors out."""
    if runtime not in RUNTIMES:
        raise ValueError(f"runtime must be one of {list(RUNTIMES)}, got {runtime!r}")
    if runtime == "eager":
        return detector
    path = export_model(detector, Path(folder) / f"model{EXPORT_SUFFIX[runtime]}", runtime)
    run = load_exported(path, threads=torch.get_num_threads())

    def forward(images: torch.Tensor, silhouettes: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        inputs = (images,) if silhouettes is None else (images, silhouettes)
        center, offset = run(*(x.float().contiguous().numpy() for x in inputs))
        return torch.from_numpy(np.array(center)), torch.from_numpy(np.array(offset))

    return forward
