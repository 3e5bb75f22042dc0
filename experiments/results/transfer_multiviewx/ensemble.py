"""Several checkpoints of one recipe as one detector: their BEV heatmaps averaged (a probe for
README "Pixels it has never seen"; not a pvhdet command).

``python experiments/results/transfer_multiviewx/ensemble.py <out folder> [--flip] <ckpt> [<ckpt> ...] -- <pvhdet test overrides>``

The overrides are those of the members' own ``pvhdet test`` (data, input size, ``norm_stats``);
the checkpoints are loaded as ``pvhdet test ckpt_path=<first> ensemble=[<the others>]`` loads them
(:func:`pvhdet.commands.build.load_module`: the others must share the first's BEV grid, input size
and inputs; the data's grid is checked). Per test frame every member runs
on the same batch; the ensemble's centre heatmap is the mean of the members' probabilities
(sigmoid of their logits), its offsets the mean of theirs (the rule of `pvhdet test ensemble=`,
:func:`pvhdet.models.ensemble.mean_outputs`), decoded as one model's
(:meth:`DetectorLitModule.detections`). The rule was fixed on the synthetic held-out scene (the
mean of logits scored within 0.1 MODA of it there). ``--flip`` (test-time augmentation) adds each
member's run on the batch mirrored left to right (:func:`mirrored`), one checkpoint alone included. Writes the job layout of a test,
``metrics.json`` (with ``members`` and ``norm_stats``) and ``per_frame.csv``, so
``ablation.py`` pairs its frames with the members' own tests.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch
from hydra import compose, initialize_config_dir

import pvhdet
from pvhdet.commands.build import load_module
from pvhdet.metrics import MODA, write_per_frame
from pvhdet.models.ensemble import mean_outputs


def mirrored(batch: dict) -> dict:
    """The batch with every view mirrored left to right and its camera with it (``u' = W - 1 - u``
    on pixel centres: ``K`` premultiplied by that map, content boxes mirrored), so each world
    point projects where the mirrored image shows it and the lift pulls the same pixels."""
    W = batch["images"].shape[-1]
    M = torch.tensor([[-1.0, 0.0, W - 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], dtype=batch["K"].dtype)
    out = dict(batch, images=batch["images"].flip(-1), K=M @ batch["K"])
    if "silhouettes" in batch:
        out["silhouettes"] = batch["silhouettes"].flip(-1)
    if "content" in batch:
        u0, v0, u1, v1 = batch["content"].unbind(-1)
        out["content"] = torch.stack([W - 1 - u1, v0, W - 1 - u0, v1], -1)
    return out


@torch.no_grad()
def ensemble_test(ckpts: list[str], overrides: list[str], flip: bool = False) -> tuple[dict, np.ndarray]:
    """The ensemble's test scores (``MODA.compute`` as floats) and per-frame rows on the data the
    overrides name (every frame of ``data.root`` with ``data.split=all``)."""
    joined = [f"ensemble=[{','.join(repr(c) for c in ckpts[1:])}]"] if len(ckpts) > 1 else []
    with initialize_config_dir(str(Path(pvhdet.__file__).parent / "conf"), version_base=None):
        cfg = compose("config", overrides=[*overrides, f"ckpt_path={ckpts[0]}", *joined, "paths.output_dir=/tmp/pvhdet_ensemble"])
    norm_stats = cfg.get("norm_stats", "running")
    module, dm, _ = load_module(cfg)  # the members joined and checked (pvhdet test ensemble=), norm_stats applied, the data's grid checked
    module.eval()
    members = list(module.net.members) if len(ckpts) > 1 else [module.net]
    dm.setup("test")
    metric = MODA(threshold_m=module.hparams.threshold_m)
    for batch in dm.test_dataloader():
        views = [batch, mirrored(batch)] if flip else [batch]
        outputs = mean_outputs([net(b, image_heads=False) for net in members for b in views])  # every member on every view
        metric.update([d["xy"] for d in module.detections(outputs, batch["frame"])], module.ground_truth(batch), batch["frame"])
    scores = {k: float(v) for k, v in metric.compute().items()}
    rows = metric.frame_rows()
    return scores | {"frames": len(rows), "members": ckpts, "flip": flip, "norm_stats": norm_stats}, rows


def main(argv: list[str]) -> None:
    if "--" not in argv:
        raise SystemExit(__doc__)
    cut = argv.index("--")
    head, overrides = argv[:cut], argv[cut + 1 :]
    flip = "--flip" in head
    head = [a for a in head if a != "--flip"]
    if len(head) < (2 if flip else 3):  # the out folder and two checkpoints, or one mirrored
        raise SystemExit(__doc__)
    out, ckpts = Path(head[0]), head[1:]
    scores, rows = ensemble_test(ckpts, overrides, flip)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(scores, indent=2) + "\n")
    write_per_frame(out / "per_frame.csv", rows)
    print(f"{out}: MODA {scores['moda']:.1f} (precision {scores['precision']:.1f}, recall {scores['recall']:.1f})")


if __name__ == "__main__":
    main(sys.argv[1:])
