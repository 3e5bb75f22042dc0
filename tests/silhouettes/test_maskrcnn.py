"""The Mask R-CNN source: person masks only, the offline weights error, a round trip from local weights."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import torch

from pvhdet.data.formats import load_index
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.silhouettes import compute_silhouettes, maskrcnn
from tests.toy_rig import IMG_SIZE, LAYOUT, SMALL_MASKRCNN, build_dataset, png_files


def test_person_mask_union_keeps_only_confident_persons():
    g = torch.Generator().manual_seed(0)
    masks = torch.rand(5, 1, 6, 7, generator=g)
    det = {
        "labels": torch.tensor([1, 3, 1, 1, 18]),
        "scores": torch.tensor([0.9, 0.99, 0.3, 0.5, 0.95]),
        "masks": masks,
    }
    union = maskrcnn.person_mask_union(det, (6, 7), score_threshold=0.5)
    assert torch.equal(union, torch.maximum(masks[0, 0], masks[3, 0]))
    none = {"labels": torch.tensor([3]), "scores": torch.tensor([0.99]), "masks": masks[:1]}
    assert torch.equal(maskrcnn.person_mask_union(none, (6, 7)), torch.zeros(6, 7))


def test_coco_weights_offline_error_names_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    monkeypatch.setenv("PVHDET_OFFLINE", "1")
    with pytest.raises(RuntimeError) as info:
        maskrcnn.build_model("coco")
    assert str(tmp_path / "hub" / "checkpoints" / "maskrcnn_resnet50_fpn_v2_coco-73cbd019.pth") in str(info.value)
    assert "weights=" in str(info.value)
    with pytest.raises(FileNotFoundError, match="nope.pth"):
        maskrcnn.build_model(tmp_path / "nope.pth")


def test_maskrcnn_round_trip_from_local_weights(tmp_path, weights_file, one_thread):
    build_dataset(tmp_path, frames=3, people=3, seed=3)
    index = load_index(tmp_path, LAYOUT)
    kwargs = dict(weights=weights_file, score_threshold=0.0, **SMALL_MASKRCNN)
    assert compute_silhouettes(index, "maskrcnn", batch_size=4, progress=False, **kwargs) == 2 * 3
    assert len(png_files(tmp_path, "maskrcnn")) == 2 * 3
    model = maskrcnn.build_model(weights_file, **SMALL_MASKRCNN)
    for v, f in [(0, 0), (1, 2)]:
        rgb = cv2.cvtColor(cv2.imread(str(index.image_paths[f][v])), cv2.COLOR_BGR2RGB)
        with torch.inference_mode():
            det = model([torch.from_numpy(rgb).permute(2, 0, 1).float() / 255])[0]
        expected = det["masks"][det["labels"] == 1, 0].amax(0).numpy()  # every person detection (threshold 0)
        stored = read_mask(silhouette_path(tmp_path, LAYOUT, "maskrcnn", v, f), IMG_SIZE)
        assert expected.shape == IMG_SIZE and expected.max() > 0.5
        assert np.abs(stored - expected).max() <= 1.0 / 255 + 1e-3
