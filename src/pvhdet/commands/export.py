"""``pvhdet export ckpt_path=<file.ckpt> [format=onnx|openvino|torch] [rig=<dir>]``: a deployable
model for one fixed rig.

The checkpoint's network is fixed to the rig's cameras at its training input size
(:class:`pvhdet.models.fixed_rig.FixedRigDetector`: the sampling plan baked in as constants) and
written as ONNX (run with onnxruntime), OpenVINO IR (``.xml`` + ``.bin``, the ``torch.export``
program converted, fp32 weights; run by OpenVINO's CPU plugin) or a ``torch.export`` program (``.pt2``). Inputs:
``images`` V x 3 x H x W RGB in [0, 1] (and ``silhouettes`` V x 1 x H x W in [0, 1] for a model
with an occupancy volume); outputs: ``center`` 1 x 1 x Y x X logits and ``offset`` 1 x 2 x Y x X.
The rig defaults to the checkpoint's training data folder. Beside the model, ``<name>.json``
says what a deployment needs to decode (BEV grid, decoding thresholds, camera order, input size)
and the parity check: the exported file run by its runtime against the eager checkpoint (with the
plan built from the cameras, as in training) on random inputs, max |difference| of the heatmap
logits and probabilities, printed too.
"""

from __future__ import annotations

import json
import logging
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig

from pvhdet.commands.build import load_checkpoint, output_dir, resolve_ckpt, rig_detector
from pvhdet.data.formats import read_rig
from pvhdet.errors import ConfigError
from pvhdet.models.fixed_rig import EXPORT_SUFFIX, example_inputs, export_model, load_exported

log = logging.getLogger(__name__)


def main(cfg: DictConfig) -> dict[str, float]:
    if cfg.format not in EXPORT_SUFFIX:
        raise ConfigError(f"format must be one of {sorted(EXPORT_SUFFIX)}, got {cfg.format!r}")
    if cfg.get("out") and Path(cfg.out).suffix != EXPORT_SUFFIX[cfg.format]:
        raise ConfigError(f"out={cfg.out} must end in {EXPORT_SUFFIX[cfg.format]} for format={cfg.format}")
    ckpt = resolve_ckpt(cfg, required=True)
    module = load_checkpoint(ckpt).eval()
    data = module.hparams.data or {}
    rig = cfg.rig or data.get("root")
    if not rig or not Path(rig).is_dir():
        raise ConfigError(f"the checkpoint's data folder {rig!r} is not here: give rig=<folder with dataset.yaml and calibrations/>")
    layout, cameras = read_rig(rig, cfg.rig_format if cfg.rig else data.get("format", "auto"))
    raw_dist = [c.dist for c in cameras]
    distorted = [c.name for c in cameras if c.distorted]
    if distorted:  # the exported graph is pinhole: whoever feeds it undistorts (README "Export")
        log.warning("cameras %s have lens distortion: feed the exported model undistorted images (K kept, coefficients in the .json)", distorted)
    cameras = [c.undistorted() for c in cameras]
    detector, views = rig_detector(module, cameras)
    path = Path(cfg.out) if cfg.get("out") else output_dir(cfg) / f"pvhdet_{layout.name}{EXPORT_SUFFIX[cfg.format]}"
    path.parent.mkdir(parents=True, exist_ok=True)
    export_model(detector, path, cfg.format)
    parity = parity_check(module, detector, views, path)
    print(f"exported {path} ({cfg.format}); parity vs the eager checkpoint: max |heatmap logit difference| {parity['center_logits_max_abs']:.2e}, "
          f"probability {parity['center_probability_max_abs']:.2e}, offset {parity['offset_max_abs']:.2e}")  # fmt: skip
    spec = {
        "model": path.name,
        "format": cfg.format,
        "checkpoint": str(ckpt),
        "rig": str(rig),
        "cameras": list(layout.camera_names),
        "undistort": {  # per camera: undistort its frames with these before the model (K kept); zeros: nothing to do
            c.name: {"camera_matrix": c.K.tolist(), "distortion_coefficients": d.tolist()} for c, d in zip(cameras, raw_dist)
        },
        "inputs": {"images": [detector.views, 3, *detector.image_size]}
        | ({"silhouettes": [detector.views, 1, *detector.image_size]} if detector.needs_silhouettes else {}),
        "silhouettes": data.get("silhouettes"),
        "bev": asdict(module.bev_grid),
        "grid": module.grid.fields(),
        "position_grid": asdict(module.position_grid),
        "decode": module.decode_cfg,
        "parity": parity,
    }
    path.with_suffix(".json").write_text(json.dumps(spec, indent=2))
    return parity


def parity_check(module, detector, views: dict[str, torch.Tensor], path: Path) -> dict[str, float]:
    """Max |exported - eager| on seeded random inputs; eager is the checkpoint's network on a
    batch of the rig (its plan built from the cameras, as in training and ``pvhdet predict``)."""
    inputs = example_inputs(detector, seed=1)
    batch = {k: v[None] for k, v in views.items()} | {"images": inputs[0][None]}
    if detector.needs_silhouettes:
        batch["silhouettes"] = inputs[1][None]
    with torch.no_grad():
        eager = module.net(batch)
    center, offset = load_exported(path)(*(x.numpy() for x in inputs))
    ref_center, ref_offset = eager["center"].numpy(), eager["offset"].numpy()
    sigmoid = lambda x: 1.0 / (1.0 + np.exp(-x))
    return {
        "center_logits_max_abs": float(np.abs(center - ref_center).max()),
        "center_probability_max_abs": float(np.abs(sigmoid(center) - sigmoid(ref_center)).max()),
        "offset_max_abs": float(np.abs(offset - ref_offset).max()),
    }
