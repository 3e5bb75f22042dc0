"""The DataModule: ordered, disjoint splits; rendering, indexing and loading a synthetic dataset."""

from __future__ import annotations

import json

import cv2
import pytest
import torch
import torch.nn.functional as F

from pvhdet.data.datamodule import MultiviewDataModule, split_frames
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.data.photometric import PRESETS
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.simulator import SyntheticDataset
from tests.helpers import module_for


def test_split_is_ordered_and_disjoint():
    frames = list(range(0, 2000, 5))
    train, val, test = split_frames(frames, 0.9, 0.1)
    assert test == frames[360:] and len(val) == 36 and train + val == frames[:360]
    train, val, test = split_frames(frames, 0.9, 0.0)
    assert val == [] and len(train) == 360


def ring_datamodule(root, **options) -> MultiviewDataModule:
    """A 3-camera ring dataset of 10 frames rendered at ``root`` (its rendered silhouettes
    configured), with the DataModule ``options``."""
    dm = MultiviewDataModule(
        root=str(root),
        format="generic",
        num_views=3,
        input_size=(64, 112),
        bev_cell=0.4,
        silhouettes="rendered",
        synth=SyntheticDataset("ring", frames=10, image_scale=0.1, ring_cameras=3, workers=1, progress=False),
        **options,
    )
    dm.prepare_data()
    return dm


def test_datamodule_renders_and_loads(tmp_path):
    dm = ring_datamodule(tmp_path / "ring")
    with pytest.raises(ConfigError, match=r"call serve\(net\)"):
        dm.setup("fit")  # targets would be drawn at a guessed stride
    assert dm.serve(module_for(["occupancy=pvh"]).net).silhouettes == "rendered"
    dm.setup("fit")
    batch = next(iter(dm.train_dataloader()))
    assert batch["images"].shape == (1, 3, 3, 64, 112) and batch["silhouettes"].shape == (1, 3, 1, 64, 112)
    assert batch["target_center"].shape == (1, 1, 30, 30)
    assert len(dm.datasets["train"]) == 8 and len(dm.datasets["val"]) == 1 and len(dm.datasets["test"]) == 1


def test_serving_a_model_is_one_step_without_side_effects(tmp_path):
    """A baseline is served no silhouettes (none are read) and targets at its encoder's stride; the
    configured source stays as it was, so the same DataModule serves a PVH model next."""
    dm = ring_datamodule(tmp_path / "ring")
    baseline = module_for(["occupancy=none", "fusion=none"]).net
    served = dm.serve(baseline)
    assert served.silhouettes is None and served.image_stride == baseline.encoder.stride
    dm.setup("fit")
    assert "silhouettes" not in dm.datasets["train"][0]
    assert dm.silhouettes == "rendered" and dm.serve(module_for(["occupancy=pvh"]).net).silhouettes == "rendered"
    dm.setup("fit")
    assert "silhouettes" in dm.datasets["train"][0]


def test_a_soft_source_recorded_at_another_threshold_is_refused(tmp_path):
    """Soft masks recorded for threshold 0.7 are refused by an occupancy that binarises at 0.5 (the
    error names source.json); binary masks serve any threshold strictly between 0 and 1."""
    dm = ring_datamodule(tmp_path / "ring")
    manifest = tmp_path / "ring" / "silhouettes" / "rendered" / "source.json"
    assert json.loads(manifest.read_text())["values"] == "binary"
    dm.serve(module_for(["occupancy=pvh", "occupancy.mask_threshold=0.3"]).net)
    manifest.write_text(json.dumps({**json.loads(manifest.read_text()), "values": "soft", "threshold": 0.7}))
    with pytest.raises(DatasetError, match=r"source\.json: soft masks recorded for threshold 0\.7, but the occupancy binarises at 0\.5"):
        dm.serve(module_for(["occupancy=pvh"]).net)
    assert dm.serve(module_for(["occupancy=pvh", "occupancy.mask_threshold=0.7"]).net).silhouettes == "rendered"


def test_a_silhouette_head_is_served_its_mask_targets_whatever_its_occupancy(tmp_path):
    """A baseline with a silhouette head reads no occupancy silhouettes but the rendered masks as
    its targets: the share of each 4 x 4 block of the network-size mask that is person (checked
    against OpenCV's resize and torch's average pooling); without data.mask_targets it is refused."""
    dm = ring_datamodule(tmp_path / "ring")
    served = dm.serve(module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true"]).net)
    assert served.silhouettes is None and served.mask_targets == "rendered"
    dm.setup("fit")
    sample = dm.datasets["test"][0]
    assert "silhouettes" not in sample and sample["target_img_silhouette"].shape == (3, 1, 16, 28)
    index, frame = dm.index, dm.splits()["test"][0]
    for v in range(3):
        stored = read_mask(silhouette_path(index.root, index.layout, "rendered", v, frame), index.image_size)
        network = cv2.resize(stored, (112, 64), interpolation=cv2.INTER_AREA)
        expected = F.avg_pool2d(torch.from_numpy(network)[None, None], 4)[0]
        torch.testing.assert_close(sample["target_img_silhouette"][v], expected, atol=1e-6, rtol=0)
    assert sample["target_img_silhouette"].max() == 1.0  # someone is fully in view
    assert dm.serve(module_for(["occupancy=none", "fusion=none"]).net).mask_targets is None
    elsewhere = ring_datamodule(tmp_path / "ring", mask_targets="boxes")  # masks this dataset does not have
    elsewhere.serve(module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true"]).net)
    elsewhere.setup("test")  # a test is only not scored on them
    assert "target_img_silhouette" not in elsewhere.datasets["test"][0]
    with pytest.raises(DatasetError, match="silhouettes 'boxes' are missing"):
        elsewhere.setup("fit")
    with pytest.raises(ConfigError, match="model.silhouette_head=true needs data.mask_targets"):
        ring_datamodule(tmp_path / "ring", mask_targets=None).serve(module_for(["model.silhouette_head=true"]).net)


def test_photometric_augmentation_is_for_the_training_frames_only(tmp_path):
    dm = ring_datamodule(tmp_path / "ring", photometric="strong")
    dm.serve(module_for(["occupancy=none", "fusion=none"]).net)
    dm.setup("fit")
    assert dm.datasets["train"].photometric == PRESETS["strong"]
    assert dm.datasets["val"].photometric is None and dm.datasets["test"].photometric is None
    with pytest.raises(ConfigError, match="data.photometric: unknown preset"):
        ring_datamodule(tmp_path / "ring", photometric="extreme")
