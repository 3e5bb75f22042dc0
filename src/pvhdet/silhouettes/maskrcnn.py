"""Mask R-CNN person silhouettes (torchvision ``maskrcnn_resnet50_fpn_v2``), as in the paper.

Weights: ``"coco"`` is torchvision's ``MaskRCNN_ResNet50_FPN_V2_Weights.COCO_V1`` (downloaded into
the torch hub cache on first use); offline, or with ``PVHDET_OFFLINE=1`` when the file is not in
that cache, a RuntimeError says which file to put where. Any other value is the path of a local
``state_dict`` file (loaded with ``weights_only=True``). No backbone weights are ever downloaded.

The silhouette of an image is the pixelwise maximum of the soft masks of its detections of COCO
label 1 (person) scoring at least ``score_threshold``; other classes are ignored.
"""

from __future__ import annotations

import os
import pickle
from collections.abc import Iterator, Sequence
from pathlib import Path
from urllib.parse import urlparse

import cv2
import numpy as np
import torch
from torchvision.models.detection import MaskRCNN, MaskRCNN_ResNet50_FPN_V2_Weights, maskrcnn_resnet50_fpn_v2

from pvhdet.data.formats import DatasetIndex
from pvhdet.data.images import read_image
from pvhdet.data.masks import mask_size
from pvhdet.errors import DatasetError

PERSON_LABEL = 1  # COCO category "person" in torchvision's label space
COCO_NUM_CLASSES = 91
COCO_WEIGHTS = MaskRCNN_ResNet50_FPN_V2_Weights.COCO_V1


def coco_weights_cache_path() -> Path:
    """Where torchvision looks for (and downloads) the COCO weights file."""
    return Path(torch.hub.get_dir()) / "checkpoints" / Path(urlparse(COCO_WEIGHTS.url).path).name


def _missing_weights_message(reason: str) -> str:
    path = coco_weights_cache_path()
    return (
        f"Mask R-CNN COCO weights are not available ({reason}). Download {COCO_WEIGHTS.url} and put it at "
        f"{path} (the torch hub cache, TORCH_HOME), or pass weights=<path to a local state_dict .pth>."
    )


def build_model(weights: str | Path = "coco", device: str | torch.device = "cpu", **model_kwargs) -> MaskRCNN:
    """Mask R-CNN v2 in eval mode on ``device``; ``model_kwargs`` go to torchvision's MaskRCNN.

    Useful ``model_kwargs``: ``min_size`` / ``max_size`` (input resize, default 800 / 1333),
    ``rpn_post_nms_top_n_test``, ``box_detections_per_img``, ``box_score_thresh``.
    """
    if str(weights) == "coco":
        cached = coco_weights_cache_path().is_file()
        if not cached and os.environ.get("PVHDET_OFFLINE") == "1":
            raise RuntimeError(_missing_weights_message("PVHDET_OFFLINE=1 and the file is not in the torch hub cache"))
        try:
            model = maskrcnn_resnet50_fpn_v2(weights=COCO_WEIGHTS, weights_backbone=None, **model_kwargs)
        except OSError as exc:  # URLError and socket errors are OSErrors
            raise RuntimeError(_missing_weights_message(f"download failed: {exc}")) from exc
    else:
        path = Path(weights)
        if not path.is_file():
            raise FileNotFoundError(f"Mask R-CNN weights file {path} does not exist (weights='coco' uses torchvision's)")
        model = maskrcnn_resnet50_fpn_v2(weights=None, weights_backbone=None, num_classes=COCO_NUM_CLASSES, **model_kwargs)
        try:
            model.load_state_dict(torch.load(path, map_location="cpu", weights_only=True))
        except (RuntimeError, AttributeError, TypeError, EOFError, pickle.UnpicklingError) as exc:
            raise ValueError(f"{path} is not a maskrcnn_resnet50_fpn_v2 state_dict with {COCO_NUM_CLASSES} classes: {exc}") from None
    return model.eval().to(device)


def person_mask_union(detection: dict[str, torch.Tensor], size: tuple[int, int], score_threshold: float = 0.5) -> torch.Tensor:
    """Pixelwise max of the soft masks of person detections scoring >= ``score_threshold``.

    ``detection`` is one torchvision output: ``labels`` N, ``scores`` N, ``masks`` N x 1 x H x W
    in [0, 1]. Returns float32 H x W (zeros when no person qualifies).
    """
    keep = (detection["labels"] == PERSON_LABEL) & (detection["scores"] >= score_threshold)  # N
    masks = detection["masks"][keep, 0]  # K x H x W
    if masks.shape[0] == 0:
        return torch.zeros(size, dtype=torch.float32, device=detection["masks"].device)
    if masks.shape[-2:] != tuple(size):
        raise ValueError(f"detection masks are {tuple(masks.shape[-2:])}, expected {tuple(size)}")
    return masks.amax(dim=0).float()


def predict_person_masks(model: MaskRCNN, images: Sequence[np.ndarray], score_threshold: float = 0.5) -> list[np.ndarray]:
    """Person silhouettes of uint8 H x W x 3 BGR ``images`` in one forward pass -> float32 H x W each."""
    device = next(model.parameters()).device
    rgb = [torch.from_numpy(cv2.cvtColor(im, cv2.COLOR_BGR2RGB)) for im in images]  # H x W x 3 each
    batch = [im.permute(2, 0, 1).to(device=device, dtype=torch.float32) / 255.0 for im in rgb]  # 3 x H x W each
    with torch.inference_mode():
        detections = model(batch)
    return [person_mask_union(d, im.shape[:2], score_threshold).cpu().numpy() for d, im in zip(detections, images)]


def to_uint8(mask: np.ndarray) -> np.ndarray:
    """Soft mask in [0, 1] -> uint8 0..255 (rounded), the on-disk encoding."""
    return np.rint(np.clip(mask, 0.0, 1.0) * 255.0).astype(np.uint8)


def maskrcnn_masks(
    index: DatasetIndex,
    todo: Sequence[tuple[int, int]],
    batch_size: int = 4,
    weights: str | Path = "coco",
    score_threshold: float = 0.5,
    device: str = "cpu",
    **model_kwargs,
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Source ``maskrcnn``: soft person silhouettes of ``todo``, ``batch_size`` images per pass."""
    if index.image_paths is None:
        raise DatasetError(index.root / "Image_subsets", "Mask R-CNN silhouettes need the camera images")
    if not 0.0 <= score_threshold <= 1.0:
        raise ValueError(f"score_threshold must be in [0, 1], got {score_threshold}")
    size = mask_size(index)
    model = build_model(weights, device, **model_kwargs)
    for start in range(0, len(todo), batch_size):
        chunk = todo[start : start + batch_size]
        images = [read_image(index.image_paths[frame][view], size) for view, frame in chunk]
        for (view, frame), mask in zip(chunk, predict_person_masks(model, images, score_threshold)):
            yield view, frame, to_uint8(mask)
