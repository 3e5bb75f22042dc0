"""The DataModule: ordered, disjoint splits; rendering, indexing and loading a synthetic dataset."""

from __future__ import annotations

from pvhdet.data.datamodule import MultiviewDataModule, split_frames
from pvhdet.simulator import SyntheticDataset


def test_split_is_ordered_and_disjoint():
    frames = list(range(0, 2000, 5))
    train, val, test = split_frames(frames, 0.9, 0.1)
    assert test == frames[360:] and len(val) == 36 and train + val == frames[:360]
    train, val, test = split_frames(frames, 0.9, 0.0)
    assert val == [] and len(train) == 360


def test_datamodule_renders_and_loads(tmp_path):
    dm = MultiviewDataModule(
        root=str(tmp_path / "ring"),
        format="generic",
        num_views=3,
        input_size=(64, 112),
        bev_cell=0.4,
        silhouettes="rendered",
        synth=SyntheticDataset("ring", frames=10, image_scale=0.1, ring_cameras=3, workers=1, progress=False),
    )
    dm.prepare_data()
    dm.setup("fit")
    batch = next(iter(dm.train_dataloader()))
    assert batch["images"].shape == (1, 3, 3, 64, 112) and batch["silhouettes"].shape == (1, 3, 1, 64, 112)
    assert batch["heatmap"].shape == (1, 1, 30, 30)
    assert len(dm.datasets["train"]) == 8 and len(dm.datasets["val"]) == 1 and len(dm.datasets["test"]) == 1
