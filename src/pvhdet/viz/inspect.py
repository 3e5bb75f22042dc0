"""Run a trained module on single samples and draw the standard figures (demo, callback, notebook)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch.utils.data import default_collate

from pvhdet.viz.bev import comparison_figure
from pvhdet.viz.occupancy import occupancy_figure
from pvhdet.viz.views import views_figure


@torch.no_grad()
def predict_sample(module, sample: dict[str, torch.Tensor]) -> dict[str, np.ndarray]:
    """One dataset sample through ``module`` (a DetectorLitModule) in eval mode.

    Returns ``heatmap`` (Y x X in [0, 1]), ``detections`` (N x 2 metres), ``scores`` (N), and
    ``occupancy`` (Z x Y x X) when the model builds one.
    """
    was_training = module.training
    module.eval()
    batch = {k: v.to(module.device) for k, v in default_collate([sample]).items()}
    out = module(batch)
    det = module.detections(out)[0]
    result = {
        "heatmap": torch.sigmoid(out["center"][0, 0].float()).cpu().numpy(),
        "detections": det["xy"].numpy(),
        "scores": det["score"].numpy(),
    }
    if "occupancy" in out:
        result["occupancy"] = out["occupancy"][0, 0].float().cpu().numpy()
    module.train(was_training)
    return result


def sample_figures(modules: dict, sample: dict[str, torch.Tensor], out_dir: Path, tag: str) -> list[Path]:
    """Heatmap comparison of all ``modules`` ({name: module}), per-view overlays of the last one,
    and the occupancy volume of the first that builds one. Returns the PNG paths."""
    preds = {name: predict_sample(m, sample) for name, m in modules.items()}
    gt = sample["world_xy"][sample["world_mask"]].double().numpy()
    any_module = next(iter(modules.values()))
    frame = int(sample["frame"])
    paths = [
        comparison_figure(
            any_module.bev_grid,
            gt,
            [(n, p["heatmap"], p["detections"]) for n, p in preds.items()],
            out_dir / f"{tag}_bev_frame{frame}.png",
            f"frame {frame}",
        )
    ]
    last_name = list(preds)[-1]
    paths.append(views_figure(sample, preds[last_name]["detections"], out_dir / f"{tag}_views_{last_name}_frame{frame}.png", silhouettes=True))
    for name, p in preds.items():
        if "occupancy" in p:
            voxels = modules[name].net.lifter.voxels
            paths.append(occupancy_figure(p["occupancy"], voxels, out_dir / f"{tag}_occupancy_{name}_frame{frame}.png", gt))
            break
    return paths
