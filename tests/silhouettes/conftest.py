"""Fixtures of the silhouette-source tests: one torch thread, a small Mask R-CNN weights file."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from pvhdet.silhouettes import maskrcnn


@pytest.fixture
def one_thread():
    """Single-threaded torch: on the shared 2-core machine, 2 threads are up to 10x slower under load."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def weights_file(tmp_path_factory) -> Path:
    """Randomly initialised maskrcnn_resnet50_fpn_v2 weights whose classifier prefers 'person'."""
    torch.manual_seed(0)
    model = maskrcnn.maskrcnn_resnet50_fpn_v2(weights=None, weights_backbone=None, num_classes=maskrcnn.COCO_NUM_CLASSES)
    with torch.no_grad():
        model.roi_heads.box_predictor.cls_score.bias[maskrcnn.PERSON_LABEL] += 20.0
    path = tmp_path_factory.mktemp("weights") / "random_maskrcnn.pth"
    torch.save(model.state_dict(), path)
    return path
