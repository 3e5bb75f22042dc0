"""The DataModule: ordered, disjoint splits; rendering, indexing and loading a synthetic dataset; several dataset folders as one."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
import torch.nn.functional as F
import yaml

from pvhdet.data.datamodule import MultiviewDataModule, split_frames
from pvhdet.data.folders import check_alike, one_folder
from pvhdet.data.formats import DatasetIndex, load_index, resolve_layout
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.data.photometric import PRESETS
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.simulator import SyntheticDataset, synthesize
from pvhdet.simulator.rigs import ring_rig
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


# --- several folders ---------------------------------------------------------------------------


RING_LAYOUT = ring_rig(2).layout


def rigs_datamodule(root, count: int = 3, **options) -> MultiviewDataModule:
    """A DataModule over ``count`` random 2-camera rigs of 4 frames under ``root`` (rig_000, ...),
    which its prepare_data() renders."""
    synth = SyntheticDataset("random", frames=4, image_scale=0.05, ring_cameras=2, num_people=3, count=count, workers=1, progress=False)
    return MultiviewDataModule(root=str(root), format="generic", input_size=(32, 64), bev_cell=0.4, silhouettes="rendered", synth=synth, **options)


def test_several_folders_get_frame_ids_that_never_collide(tmp_path):
    """Two folders with the same frame numbers (0..3), read through a list data.root: every sample's
    frame id is folder * 100000 + frame, unique, and its ground truth is that folder's frame's."""
    rigs = rigs_datamodule(tmp_path / "rigs", count=2)
    rigs.prepare_data()
    dm = MultiviewDataModule(root=[str(f) for f in rigs.folders], format="generic", input_size=(32, 64), bev_cell=0.4, split="all")
    dm.serve(module_for(["occupancy=none", "fusion=none"]).net)
    dm.setup("test")
    test = dm.datasets["test"]
    ids = [int(test[i]["frame"]) for i in range(len(test))]
    assert ids == [0, 1, 2, 3, 100000, 100001, 100002, 100003] == dm.frames()
    for i, frame_id in enumerate(ids):
        folder, frame = divmod(frame_id, 100000)
        sample = test[i]
        expected = load_index(rigs.folders[folder], resolve_layout(rigs.folders[folder], "generic")).annotation(frame).xy
        np.testing.assert_allclose(sample["world_xy"][sample["world_mask"]].numpy(), expected, atol=1e-5)
    first, second = (test[0]["world_xy"][test[0]["world_mask"]], test[4]["world_xy"][test[4]["world_mask"]])
    assert first.shape != second.shape or not np.allclose(first, second)  # frame 0 of each folder: other walkers
    with pytest.raises(ConfigError, match="the data is 2 dataset folders .* give data.root=<one folder>"):
        dm.load()  # what reads one dataset's frame numbers (tracking) refuses several


def test_a_held_out_folder_split(tmp_path):
    """split=folders: every frame of the held-out rig is a test frame and none of it trains or
    validates; each training rig keeps its last frame for validation. split=holdout splits each rig."""
    dm = rigs_datamodule(tmp_path / "rigs", split="folders", test_folders=[-1])
    dm.prepare_data()
    splits = dm.splits()
    assert splits["test"] == [200000, 200001, 200002, 200003]
    assert splits["train"] == [0, 1, 2, 100000, 100001, 100002] and splits["val"] == [3, 100003]
    assert dm.has_validation
    middle = rigs_datamodule(tmp_path / "rigs", split="folders", test_folders=[1]).splits()
    assert middle["test"] == [100000, 100001, 100002, 100003] and middle["val"] == [3, 200003]
    per_rig = rigs_datamodule(tmp_path / "rigs", split="holdout", train_fraction=0.75, val_fraction=0.0).splits()
    assert per_rig["test"] == [3, 100003, 200003] and per_rig["val"] == []
    for bad, message in (([3], r"indices of the 3 data folders"), ([0, 1, 2], "none is left to train on"), ([], "indices of the 3")):
        with pytest.raises(ConfigError, match=message):
            rigs_datamodule(tmp_path / "rigs", split="folders", test_folders=bad)
    with pytest.raises(ConfigError, match="split=folders holds out whole folders: data.root names 1 folder"):
        MultiviewDataModule(root=str(tmp_path / "rigs" / "rig_000"), split="folders")


def test_folders_that_differ_in_grid_or_cameras_are_refused_naming_the_folder(tmp_path):
    rigs = rigs_datamodule(tmp_path / "rigs", count=2)
    rigs.prepare_data()
    other_grid = tmp_path / "other_grid"
    shutil.copytree(rigs.folders[1], other_grid)
    spec = yaml.safe_load((other_grid / "dataset.yaml").read_text())
    (other_grid / "dataset.yaml").write_text(yaml.safe_dump({**spec, "grid": {**spec["grid"], "cell": 0.05, "shape": [240, 240]}}))
    with pytest.raises(
        DatasetError, match=rf"^{re.escape(str(other_grid))}: its positionID grid .*cell=0\.05.* differs from {re.escape(str(rigs.folders[0]))}'s"
    ):
        MultiviewDataModule(root=[str(rigs.folders[0]), str(other_grid)], format="generic").indexes()
    three = synthesize("random", tmp_path / "three", frames=1, image_scale=0.05, ring_cameras=3, num_people=2, workers=1, progress=False)
    with pytest.raises(DatasetError, match=rf"^{re.escape(str(three))}: it has 3 cameras, {re.escape(str(rigs.folders[0]))} has 2"):
        MultiviewDataModule(root=[str(rigs.folders[0]), str(three)], format="generic").indexes()


def test_frame_numbers_of_several_folders_must_fit_their_id_range(tmp_path):
    """Frame 100000 of a second folder would be frame 0 of the next: refused naming the folder (one folder: any frame)."""
    long = DatasetIndex(tmp_path / "long", RING_LAYOUT, [], [0, 100000], {}, None, None)
    short = DatasetIndex(tmp_path / "short", RING_LAYOUT, [], [0, 1], {}, None, None)
    check_alike([long])
    with pytest.raises(
        DatasetError, match=rf"^{re.escape(str(tmp_path / 'long'))}: frame 100000: frame numbers of several folders must be below 100000"
    ):
        check_alike([short, long])


def test_one_folder_serves_frame_numbers_beyond_the_folder_stride(tmp_path):
    """With one folder a frame id is its frame number, however large: frame 1 of a rendered ring
    renamed to 100001 (its annotation, images and silhouettes) is served as frame 100001 with that
    file's people, not read as frame 1 of a second folder."""
    dm = ring_datamodule(tmp_path / "ring")
    root = Path(dm.folders[0])
    for path in sorted(root.rglob("*0001.*")):
        stem = path.stem
        path.rename(path.with_name(f"{int(stem) + 100000:0{len(stem)}d}{path.suffix}"))
    dm = MultiviewDataModule(root=str(root), format="generic", input_size=(64, 112), bev_cell=0.4, split="all")
    dm.serve(module_for(["occupancy=none", "fusion=none"]).net)
    dm.setup("test")
    test = dm.datasets["test"]
    ids = [int(test[i]["frame"]) for i in range(len(test))]
    assert 100001 in ids and 1 not in ids and ids == dm.frames()
    sample = test[ids.index(100001)]
    expected = load_index(root, resolve_layout(root, "generic")).annotation(100001).xy
    np.testing.assert_allclose(sample["world_xy"][sample["world_mask"]].numpy(), expected, atol=1e-5)


def test_a_command_that_reads_one_folder_refuses_a_list():
    assert one_folder("/data/rig") == Path("/data/rig")
    with pytest.raises(ConfigError, match=r"data.root names 2 folders; this command reads one dataset folder at a time"):
        one_folder(["/data/rig_000", "/data/rig_001"])


def test_prepare_data_renders_only_the_missing_rigs(tmp_path):
    """A deleted rig is rendered again with the same bytes; the complete one is left as it is."""
    dm = rigs_datamodule(tmp_path / "rigs", count=2)
    dm.prepare_data()
    kept = sorted(p for p in dm.folders[0].rglob("*") if p.is_file())
    stamps = [p.stat().st_mtime_ns for p in kept]
    image = dm.folders[1] / "Image_subsets" / "C2" / "00000003.png"
    before = image.read_bytes()
    shutil.rmtree(dm.folders[1])
    dm.prepare_data()
    assert image.read_bytes() == before and [p.stat().st_mtime_ns for p in kept] == stamps
    dm.wait_for_data()  # the other processes of a run find every rig complete


def test_a_silhouette_head_is_served_its_mask_targets_whatever_its_occupancy(tmp_path):
    """A baseline with a silhouette head reads no occupancy silhouettes but the rendered masks as
    its targets: the share of each 4 x 4 block of the network-size mask that is person (checked
    against OpenCV's resize and torch's average pooling; of each 2 x 2 block for a head on a grid
    twice as fine); without data.mask_targets it is refused."""
    dm = ring_datamodule(tmp_path / "ring")
    served = dm.serve(module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true"]).net)
    assert served.silhouettes is None and served.mask_targets == "rendered" and served.silhouette_stride == 4
    dm.setup("fit")
    sample = dm.datasets["test"][0]
    assert "silhouettes" not in sample and sample["target_img_silhouette"].shape == (3, 1, 16, 28)
    finer = ring_datamodule(tmp_path / "ring")
    upsampled = module_for(["occupancy=none", "fusion=none", "model.silhouette_head=true", "model.silhouette_upsample=2"]).net
    assert finer.serve(upsampled).silhouette_stride == 2
    finer.setup("fit")
    fine = finer.datasets["test"][0]["target_img_silhouette"]
    assert fine.shape == (3, 1, 32, 56)
    index, frame = dm.index, dm.splits()["test"][0]
    for v in range(3):
        stored = read_mask(silhouette_path(index.root, index.layout, "rendered", v, frame), index.image_size)
        network = torch.from_numpy(cv2.resize(stored, (112, 64), interpolation=cv2.INTER_AREA))[None, None]
        torch.testing.assert_close(sample["target_img_silhouette"][v], F.avg_pool2d(network, 4)[0], atol=1e-6, rtol=0)
        torch.testing.assert_close(fine[v], F.avg_pool2d(network, 2)[0], atol=1e-6, rtol=0)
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
