"""How close the hull from a head's learned masks comes to the hull from the renderer's exact
masks, by the threshold the masks are drawn at (a diagnostic for README "Pixels it has never
seen"; not a test; it chose ``two_stage_32x12_thr01``'s threshold on a training scene).

``python experiments/results/transfer_multiviewx/hull_iou.py <synthetic folder> <head ckpt> <pvh ckpt> [--out F]``

For each threshold of ``THRESHOLDS``, a copy of the rendered folder gets the head's masks at that
threshold (``pvhdet silhouettes source=learned options.threshold=t``, through
:func:`pvhdet.silhouettes.compute.compute_silhouettes`). Every frame is then read as ``pvhdet test``
reads it (``experiment=ablation_multiviewx`` at 208 x 368, ``data.split=all``) once with those
masks and once with the exact ones (``silhouettes/rendered``), and the PVH checkpoint's own
occupancy module and sampling plan build both hulls. Pooled over all frames:

- ``hull_iou``: IoU of the two binary hulls (voxels where the occupancy is > 0);
- ``bev_recall``: of the ground cells the exact hull covers (any height), the fraction the learned
  one covers too; ``bev_extra``: of the cells the learned hull covers, the fraction the exact one does not;
- ``people_in_exact_hull`` / ``people_in_learned_hull``: of the annotated people on the grid, the
  fraction whose ground cell (the BEV cell nearest their position) either hull covers at some height.

The masks are binary, so a hull is the intersection of the views' silhouette cones: a pixel a
view misses removes a voxel whatever the other views say, and one it adds is kept only where
every other view agrees. That is why the hull wants a lower threshold than the per-view mask IoU
of ``mask_iou.py`` does.
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import torch
from hydra import compose, initialize_config_dir

from pvhdet.commands.build import load_module
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.lit.module import DetectorLitModule
from pvhdet.silhouettes.compute import compute_silhouettes

THRESHOLDS = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5)
CONF = Path(__file__).resolve().parents[3] / "src" / "pvhdet" / "conf"


def test_batches(root: Path, ckpt: Path, source: str) -> tuple[DetectorLitModule, list[dict]]:
    """The PVH checkpoint's module and every batch of ``root`` with ``source`` silhouettes, as ``pvhdet test`` reads them."""
    overrides = [
        "task_name=hull_iou",
        "experiment=ablation_multiviewx",
        "data=generic",
        f"data.root={root}",
        "data.split=all",
        "data.mask_errors=null",
        f"data.silhouettes={source}",
        "model.silhouette_head=true",
        "data.input_size=[208,368]",
        "data.num_workers=0",
        f"ckpt_path={ckpt}",
    ]
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("config", overrides=overrides)
    module, dm, _ = load_module(cfg)
    dm.setup("test")
    return module.eval(), list(dm.test_dataloader())


@torch.no_grad()
def hull_agreement(module: DetectorLitModule, exact: list[dict], learned: list[dict]) -> dict:
    """The module docstring's numbers for two aligned lists of batches (same frames, same order)."""
    net, grid = module.net, module.bev_grid
    inter = union = both_cells = exact_cells = learned_cells = extra_cells = people = in_exact = in_learned = 0
    for a, b in zip(exact, learned, strict=True):
        images = a["images"]  # B x V x 3 x H x W
        plan = net.plan(a, (images.shape[-2] // net.image_stride, images.shape[-1] // net.image_stride))
        ha = net.occupancy(a["silhouettes"], plan)[:, 0] > 0  # B x Z x Y x X
        hb = net.occupancy(b["silhouettes"], plan)[:, 0] > 0
        inter += int((ha & hb).sum())
        union += int((ha | hb).sum())
        ca, cb = ha.any(1), hb.any(1)  # B x Y x X ground cells
        both_cells += int((ca & cb).sum())
        exact_cells += int(ca.sum())
        learned_cells += int(cb.sum())
        extra_cells += int((cb & ~ca).sum())
        for k in range(len(images)):  # each frame's annotated people on the grid
            xy = a["world_xy"][k][a["world_mask"][k]].numpy()  # N x 2 metres
            ij = np.rint(grid.cell_from_world(xy[grid.contains(xy)])).astype(np.int64)
            ij = ij[(ij[:, 0] < grid.nx) & (ij[:, 1] < grid.ny)]  # (ix, iy); the last node rounds up off the grid
            people += len(ij)
            in_exact += int(ca[k, ij[:, 1], ij[:, 0]].sum())
            in_learned += int(cb[k, ij[:, 1], ij[:, 0]].sum())
    return {
        "hull_iou": inter / union,
        "bev_recall": both_cells / exact_cells,
        "bev_extra": extra_cells / max(learned_cells, 1),
        "exact_cells": exact_cells,
        "learned_cells": learned_cells,
        "people": people,
        "people_in_exact_hull": in_exact / people,
        "people_in_learned_hull": in_learned / people,
    }


def hull_iou(root: Path, head: Path, pvh: Path) -> dict:
    """``{"frames": n, "by_threshold": {t: hull_agreement}}`` over every frame of ``root``."""
    module, exact = test_batches(root, pvh, "rendered")
    out: dict = {"frames": sum(len(b["images"]) for b in exact), "by_threshold": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for t in THRESHOLDS:
            copy = Path(tmp) / f"t{t}"
            shutil.copytree(root, copy, ignore=shutil.ignore_patterns("learned"))
            index = load_index(copy, resolve_layout(copy, "auto"))
            compute_silhouettes(index, "learned", progress=False, ckpt_path=str(head), threshold=t)
            out["by_threshold"][t] = hull_agreement(module, exact, test_batches(copy, pvh, "learned")[1])
            shutil.rmtree(copy)
            print(t, {k: round(v, 4) for k, v in out["by_threshold"][t].items()}, flush=True)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("root", type=Path, help="a rendered folder (with silhouettes/rendered)")
    parser.add_argument("head", type=Path, help="the checkpoint whose silhouette head draws the masks")
    parser.add_argument("pvh", type=Path, help="a PVH checkpoint: its occupancy module and sampling plan build the hulls")
    parser.add_argument("--out", type=Path, help="also write the result as JSON")
    args = parser.parse_args()
    torch.set_num_threads(1)
    result = hull_iou(args.root, args.head, args.pvh)
    best = max(result["by_threshold"], key=lambda t: result["by_threshold"][t]["hull_iou"])
    print(f"{result['frames']} frames; highest hull IoU at threshold {best}: {result['by_threshold'][best]['hull_iou']:.4f}")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
