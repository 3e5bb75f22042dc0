"""Can a separate small network draw better person masks than the detector's silhouette head?
(a diagnostic for README "Pixels it has never seen"; not a test, not part of the package).

``python experiments/results/transfer_multiviewx/segnet_probe.py <training folder> <held-out folder> [--minutes M] [--out F] [--save NET]``
(``--load NET --write FOLDER ...`` then writes its masks into folders as ``silhouettes/learned``)

Every PVH variant with learned masks is behind the baseline, and the masks are the blocker: the
32 x 12 recipe's heads score a mask IoU of 0.613 / 0.616 on held-out scene 7 and the same on a
training scene (0.61), so the head underfits rather than fails to generalise. It shares the
detector's 64-channel stride-4 features. This probe trains a separate U-Net (``UNet``: four
levels of 16 / 32 / 64 / 128 channels, two 3 x 3 conv-BN-ReLU per level, skip connections, full
input resolution) on the renderer's exact masks of the training folder's rigs (random 144 x 256
windows of the raw 270 x 480 renders, every view; random horizontal flips and per-image
brightness / contrast / saturation jitter; BCE + soft Dice, the head's loss; batches of 8, Adam
1e-3, cosine decay over the steps that fit in ``--minutes`` of wall time), then scores it as ``mask_iou.py`` scores a head: the IoU against
the exact masks pooled over every pixel of 10 frames spread over the held-out folder, every view,
at thresholds 0.2-0.6.

Decision rule, stated before the run (seed 0, ``--minutes 25`` on the 2 cores, the 32 x 12
recipe's scenes 0-30 trained, scene 7 of ``data/scene7`` scored): an IoU at 0.5 of at least
0.70 on held-out scene 7 (the heads: 0.613 / 0.616) says a separate network is worth building into ``pvhdet silhouettes
source=learned`` and retraining the two-stage PVH on; below it, this kind of network is not the
way past the masks either. The realistic frames are not used.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from itertools import pairwise
from pathlib import Path

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.data.masks import mask_size, read_mask, silhouette_path, write_manifest, write_mask_atomic

THRESHOLDS = (0.2, 0.3, 0.4, 0.5, 0.6)
CHANNELS = (16, 32, 64, 128)
RENDER = (270, 480)  # (H, W) of the renders it trains on
CROP = (144, 256)  # training windows (H, W) of the 270 x 480 renders; scored on whole views


def read_rgb(path: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """An image as 3 x H x W uint8 RGB, resized to ``size`` (H, W; area interpolation) if given."""
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if size is not None:
        bgr = cv2.resize(bgr, size[::-1], interpolation=cv2.INTER_AREA)
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB).transpose(2, 0, 1)


def pairs(root: Path, frames: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(images N x 3 x H x W uint8 RGB, masks N x H x W bool) of every view of every frame of a
    rendered folder, or of every ``rig_*`` folder under ``root`` but the last (a recipe's held-out
    scene); ``frames`` spread over each folder, as ``mask_iou.py`` picks them, or all."""
    folders = sorted(root.glob("rig_*"))[:-1] or [root]
    images, masks = [], []
    for folder in folders:
        index = load_index(folder, resolve_layout(folder, "auto"))
        size = mask_size(index)
        chosen = index.frames if frames is None else index.frames[:: max(1, len(index.frames) // frames)][:frames]
        for frame in chosen:
            for view in range(index.num_views):
                images.append(read_rgb(index.image_paths[frame][view]))
                masks.append(read_mask(silhouette_path(folder, index.layout, "rendered", view, frame), size) >= 0.5)
    return np.stack(images), np.stack(masks)


def block(cin: int, cout: int) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
    )  # fmt: skip


class UNet(nn.Module):
    """B x 3 x H x W in [0, 1] -> B x 1 x H x W person logits."""

    def __init__(self, channels: tuple[int, ...] = CHANNELS) -> None:
        super().__init__()
        self.down = nn.ModuleList(block(cin, cout) for cin, cout in zip((3, *channels[:-1]), channels))
        self.up = nn.ModuleList(block(c + c_deep, c) for c, c_deep in pairwise(channels))
        self.out = nn.Conv2d(channels[0], 1, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        skips = []
        for k, down in enumerate(self.down):
            x = down(F.max_pool2d(x, 2) if k else x)
            skips.append(x)
        for up, skip in zip(reversed(self.up), reversed(skips[:-1])):
            x = up(torch.cat([skip, F.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)], 1))
        return self.out(x)


def jitter(x: torch.Tensor, rng: torch.Generator) -> torch.Tensor:
    """Per image: a horizontal flip (half of them) is done by the caller; here brightness x [0.6,
    1.4], contrast x [0.6, 1.4] about the image mean, saturation x [0.5, 1.5]. B x 3 x H x W."""
    b = x.shape[0]
    u = torch.rand(b, 3, 1, 1, 1, generator=rng)
    x = x * (0.6 + 0.8 * u[:, 0])
    mean = x.mean((1, 2, 3), keepdim=True)
    x = (x - mean) * (0.6 + 0.8 * u[:, 1]) + mean
    grey = x.mean(1, keepdim=True)
    x = (x - grey) * (0.5 + u[:, 2]) + grey
    return x.clamp(0, 1)


def crops(images: np.ndarray, masks: np.ndarray, rng: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """A random ``CROP`` window of each image and its mask: B x 3 x h x w in [0, 1], B x 1 x h x w."""
    h, w = CROP
    top = torch.randint(0, images.shape[2] - h + 1, (len(images),), generator=rng).tolist()
    left = torch.randint(0, images.shape[3] - w + 1, (len(images),), generator=rng).tolist()
    x = np.stack([im[:, t : t + h, s : s + w] for im, t, s in zip(images, top, left)])
    y = np.stack([m[t : t + h, s : s + w] for m, t, s in zip(masks, top, left)])
    return torch.from_numpy(x).float() / 255, torch.from_numpy(y).float()[:, None]


def loss_fn(logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    p = torch.sigmoid(logits)
    dice = 1 - (2 * (p * target).sum((1, 2, 3)) + 1) / (p.sum((1, 2, 3)) + target.sum((1, 2, 3)) + 1)
    return F.binary_cross_entropy_with_logits(logits, target) + dice.mean()


def train(images: np.ndarray, masks: np.ndarray, minutes: float, batch: int = 8, seed: int = 0) -> tuple[UNet, dict]:
    """The net trained for about ``minutes`` of wall time (steps fixed after timing the first 10)."""
    torch.manual_seed(seed)
    rng = torch.Generator().manual_seed(seed)
    net = UNet()
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    order = np.random.default_rng(seed).permutation(len(images))
    step, start, steps, losses = 0, time.perf_counter(), None, []
    while steps is None or step < steps:
        idx = order[(step * batch) % len(order) : (step * batch) % len(order) + batch]
        x, y = crops(images[idx], masks[idx], rng)
        x = jitter(x, rng)
        flip = torch.rand(len(idx), generator=rng) < 0.5
        x[flip], y[flip] = x[flip].flip(-1), y[flip].flip(-1)
        if steps is not None:
            for group in opt.param_groups:
                group["lr"] = 1e-3 * 0.5 * (1 + math.cos(math.pi * step / steps))
        loss = loss_fn(net(x), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        step += 1
        if step == 10:
            steps = max(10, int(minutes * 60 / ((time.perf_counter() - start) / 10)))
            print(f"{(time.perf_counter() - start) / 10:.2f} s a step: {steps} steps, {steps * batch / len(images):.1f} epochs", flush=True)
        if step % 200 == 0:
            print(f"step {step}/{steps}: loss {np.mean(losses[-200:]):.3f}", flush=True)
    return net, {
        "steps": step,
        "epochs": step * batch / len(images),
        "seconds": time.perf_counter() - start,
        "final_loss": float(np.mean(losses[-100:])),
    }


def probabilities(net: UNet, images: np.ndarray) -> np.ndarray:
    """The net's person probabilities, B x H x W, of B x 3 x H x W uint8 RGB images."""
    return torch.sigmoid(net(torch.from_numpy(images).float() / 255))[:, 0].numpy()


@torch.no_grad()
def iou(net: UNet, images: np.ndarray, masks: np.ndarray) -> dict[float, float]:
    net.eval()
    inter, union = np.zeros(len(THRESHOLDS)), np.zeros(len(THRESHOLDS))
    for k in range(0, len(images), 8):
        p = probabilities(net, images[k : k + 8])
        truth = masks[k : k + 8]
        for j, t in enumerate(THRESHOLDS):
            inter[j] += (truth & (p >= t)).sum()
            union[j] += (truth | (p >= t)).sum()
    return {t: float(i / u) for t, i, u in zip(THRESHOLDS, inter, union)}


@torch.no_grad()
def write_masks(net: UNet, root: Path, threshold: float = 0.5, size: tuple[int, int] = RENDER) -> int:
    """The net's binary masks (person where p >= ``threshold``) of every view of every frame of
    ``root`` (a folder, or each ``rig_*`` folder under it), as ``silhouettes/learned`` with its
    manifest, so that ``data.silhouettes=learned`` reads them. Each view is resized to ``size``
    (H, W; the renders it trained on) and its probabilities back to the stored size. Returns the
    number of masks written."""
    net.eval()
    written = 0
    for folder in sorted(root.glob("rig_*")) or [root]:
        index = load_index(folder, resolve_layout(folder, "auto"))
        h, w = mask_size(index)
        for frame in index.frames:
            p = probabilities(net, np.stack([read_rgb(path, size) for path in index.image_paths[frame]]))  # V x size
            for view, prob in enumerate(p):
                prob = cv2.resize(prob, (w, h), interpolation=cv2.INTER_LINEAR)
                write_mask_atomic(
                    silhouette_path(folder, index.layout, "learned", view, frame), np.where(prob >= threshold, 255, 0).astype(np.uint8), durable=False
                )
                written += 1
        write_manifest(folder, "learned", {"net": "segnet_probe.UNet", "threshold": threshold, "size": list(size)})
    return written


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("train_root", type=Path, nargs="?", help="rendered training folder(s): rig_* under it, the last one left out")
    parser.add_argument("test_root", type=Path, nargs="?", help="a rendered held-out folder")
    parser.add_argument("--minutes", type=float, default=20.0)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", type=Path)
    parser.add_argument("--save", type=Path, help="write the trained net's state_dict here")
    parser.add_argument("--load", type=Path, help="skip training: this saved state_dict, for --write")
    parser.add_argument("--write", type=Path, nargs="*", default=[], help="folders to write the net's masks into (silhouettes/learned)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if args.load:
        net = UNet()
        net.load_state_dict(torch.load(args.load, weights_only=True))
        for root in args.write:
            print(root, write_masks(net, root), "masks", flush=True)
        return
    images, masks = pairs(args.train_root)
    print(f"{len(images)} training views, {masks.mean():.3f} of their pixels person", flush=True)
    net, run = train(images, masks, args.minutes)
    test_images, test_masks = pairs(args.test_root, frames=10)
    result = {
        "train_views": len(images),
        "channels": CHANNELS,
        **run,
        "train_iou": iou(net, images[:480], masks[:480]),
        "heldout_iou": iou(net, test_images, test_masks),
    }
    print(json.dumps(result, indent=1))
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    if args.save:
        torch.save(net.state_dict(), args.save)


if __name__ == "__main__":
    main()
