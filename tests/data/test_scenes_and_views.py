"""The test split as scenes of their own (HeldOutScenes with data.split=folders) and a subset of the
rig's cameras (data.views), on tiny rendered ring datasets."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.data.datamodule import MultiviewDataModule
from pvhdet.errors import ConfigError
from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.simulator import SyntheticDataset
from pvhdet.simulator.held_out import HeldOutScenes
from tests.helpers import module_for

RING = dict(rig="ring", frames=10, image_scale=0.1, ring_cameras=3, workers=1, progress=False)


@pytest.fixture(scope="module")
def ring_root(tmp_path_factory):
    """A 3-camera ring dataset of 10 frames, rendered once for the module."""
    root = tmp_path_factory.mktemp("ring") / "ring"
    SyntheticDataset(**RING).write(root)
    return root


def ring(root, synth=None, **options) -> MultiviewDataModule:
    """A DataModule over the ring at ``root`` serving a PVH model (silhouettes loaded), no augmentation."""
    dm = MultiviewDataModule(
        root=str(root), format="generic", num_views=3, input_size=(64, 112), bev_cell=0.4, silhouettes="rendered",
        synth=synth or SyntheticDataset(**RING), augment=False, **options,
    )  # fmt: skip
    dm.prepare_data()
    dm.serve(module_for(["occupancy=pvh"]).net)
    return dm


def test_held_out_scenes_are_the_test_split_with_other_walkers(ring_root):
    scenes = HeldOutScenes(**RING, test_seeds=(7, 8), test_frames=3)
    dm = ring(ring_root, scenes, split="folders", test_folders=[1, 2], val_fraction=0.0)
    assert dm.folders == [ring_root, ring_root.parent / "ring_test_scenes" / "scene_7", ring_root.parent / "ring_test_scenes" / "scene_8"]
    dm.setup("test")
    test = dm.datasets["test"]
    assert [int(test[i]["frame"]) for i in range(len(test))] == [k * FOLDER_STRIDE + f for k in (1, 2) for f in range(3)]
    trained, *held = dm.indexes()
    assert len(dm.splits()["train"]) == 10 and all(f < FOLDER_STRIDE for f in dm.splits()["train"])  # the whole ring clip trains
    for k, scene in enumerate(held):
        assert len(scene.frames) == 3
        assert not np.array_equal(scene.annotation(scene.frames[0]).xy, trained.annotation(trained.frames[0]).xy)  # other walkers
        sample = test[3 * k]
        assert np.allclose(sample["world_xy"][sample["world_mask"]].numpy(), scene.annotation(scene.frames[0]).xy, atol=1e-5)


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"test_seeds": (1, 0)}, "seed of the training data"),
        ({"test_seeds": ()}, "distinct non-negative"),
        ({"test_seeds": (1,), "count": 2}, "synth.count"),
        ({"test_seeds": (1,), "rig": "wildtrack", "ring_cameras": 4}, "real annotated"),
        ({"test_seeds": (1,), "rig": "random"}, "other rigs"),
    ],
)
def test_held_out_scenes_refuse_what_would_not_be_unseen_scenes(options, message):
    with pytest.raises(ConfigError, match=message):
        HeldOutScenes(**(RING | options))


def test_held_out_scenes_on_the_wildtrack_rig_take_simulated_walkers():
    """With num_people the wildtrack rig's scenes have walkers of their own, so test scenes are unseen."""
    scenes = HeldOutScenes(**(RING | {"test_seeds": (1,), "rig": "wildtrack", "ring_cameras": 4, "num_people": 5}))
    (_, train), (_, test) = scenes.parts("/data/x")
    assert (train["num_people"], test["num_people"], test["seed"]) == (5, 5, 1)


def test_views_keep_a_subset_of_the_cameras_and_every_person(ring_root):
    whole, dm = ring(ring_root), ring(ring_root, views=[2, 0])
    dm.setup("fit")
    whole.setup("fit")
    sample, full = dm.datasets["train"][0], whole.datasets["train"][0]
    assert sample["images"].shape[0] == 2 and sample["silhouettes"].shape[0] == 2
    assert dm.index.layout.image_dirs == (whole.index.layout.image_dirs[2], whole.index.layout.image_dirs[0])
    frame = dm.index.frames[0]
    assert np.array_equal(dm.index.annotation(frame).boxes, whole.index.annotation(frame).boxes[:, [2, 0]], equal_nan=True)
    assert np.array_equal(sample["world_xy"].numpy(), full["world_xy"].numpy())  # the same people to detect
    assert np.array_equal(sample["images"][0].numpy(), full["images"][2].numpy())


@pytest.mark.parametrize("views", [[], [0, 0], [3], [1.5]])
def test_bad_views_are_refused_naming_the_option(ring_root, views):
    dm = MultiviewDataModule(root=str(ring_root), format="generic", input_size=(64, 112), bev_cell=0.4, synth=SyntheticDataset(**RING), views=views)
    with pytest.raises(ConfigError, match=r"data\.views"):
        dm.load()
