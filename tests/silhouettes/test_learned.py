"""Source ``learned``: a checkpoint's silhouette head writes masks through the resumable driver
(right size, binary, a manifest naming the checkpoint and threshold) that a dataset reads; bad
options are one-line errors naming the file; a short real training run raises the masks' IoU."""

from __future__ import annotations

import json
import shutil

import lightning as L
import numpy as np
import pytest
import torch

from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.formats import load_index
from pvhdet.data.masks import read_mask, silhouette_path, write_mask_atomic
from pvhdet.errors import CheckpointError, ConfigError, DatasetError
from pvhdet.lit.module import DetectorLitModule
from pvhdet.models.losses import silhouette_loss
from pvhdet.silhouettes import compute_silhouettes
from pvhdet.silhouettes.learned import load_segmenter
from pvhdet.silhouettes.quality import iou_scores, read_source_masks
from tests.helpers import TINY_BEV, module_for
from tests.toy_rig import IMG_SIZE, LAYOUT, build_dataset, png_files

HEAD = ["occupancy=none", "fusion=none", "model.silhouette_head=true", "model.head_channels=16"]


def save_checkpoint(module, path):
    """``module`` as `pvhdet fit` would checkpoint it (a Lightning Trainer writes the file)."""
    trainer = L.Trainer(logger=False, enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False)
    trainer.strategy.connect(module)
    trainer.save_checkpoint(path)
    return path


def toy_dataset(root, frames: int = 4):
    """The toy rig (2 cameras, 120 x 160 images) with its exact masks stored as ``rendered``."""
    gt = build_dataset(root, frames=frames, people=3, seed=2)
    for (v, f), mask in gt.items():
        write_mask_atomic(silhouette_path(root, LAYOUT, "rendered", v, f), mask.astype(np.uint8) * 255)
    return load_index(root, LAYOUT)


@pytest.fixture(scope="module")
def untrained(tmp_path_factory):
    """An untrained checkpoint with a silhouette head (input 48 x 64) and one without."""
    folder = tmp_path_factory.mktemp("ckpt")
    torch.manual_seed(0)
    head = save_checkpoint(module_for([*HEAD, "data.input_size=[48,64]"]), folder / "head.ckpt")
    plain = save_checkpoint(module_for(["occupancy=none", "fusion=none", "data.input_size=[48,64]"]), folder / "plain.ckpt")
    return head, plain


def test_learned_masks_are_written_at_the_image_size_and_read_by_a_dataset(tmp_path, untrained, one_thread):
    head, _ = untrained
    index = toy_dataset(tmp_path)
    assert compute_silhouettes(index, "learned", batch_size=3, progress=False, ckpt_path=str(head), threshold=0.1) == 2 * 4
    files = png_files(tmp_path, "learned")
    assert len(files) == 8
    values = np.unique(np.concatenate([np.unique(read_mask(p, IMG_SIZE)) for p in files]))
    assert set(values) <= {0.0, 1.0}
    manifest = json.loads((tmp_path / "silhouettes" / "learned" / "source.json").read_text())
    assert manifest["values"] == "binary" and manifest["options"] == {
        "ckpt_path": str(head),
        "threshold": 0.1,
        "device": "cpu",
        "norm_stats": "running",
    }
    sample = MultiviewFrames(index, index.frames, (48, 64), TargetSpec(TINY_BEV), silhouette_source="learned")[0]
    assert sample["silhouettes"].shape == (2, 1, 48, 64)
    # the masks are the head's probabilities at the image size, thresholded
    images = MultiviewFrames(index, index.frames[:1], (48, 64), TargetSpec(TINY_BEV))[0]["images"]
    net = DetectorLitModule.load_from_checkpoint(head, map_location="cpu").net  # Lightning's loader, not the source's
    with torch.no_grad():
        expected = net.eval().segment(images, IMG_SIZE)[:, 0].numpy() >= 0.1
    stored = np.stack([read_mask(silhouette_path(tmp_path, LAYOUT, "learned", v, 0), IMG_SIZE) > 0.5 for v in range(2)])
    assert (stored == expected).mean() > 0.999
    assert compute_silhouettes(index, "learned", progress=False, ckpt_path=str(head), threshold=0.1) == 0  # resumed: all there
    assert compute_silhouettes(index, "learned", progress=False, ckpt_path=str(head)) == 0  # all there: kept, with a warning
    assert json.loads((tmp_path / "silhouettes" / "learned" / "source.json").read_text())["options"]["threshold"] == 0.1
    files[0].unlink()
    with pytest.raises(DatasetError, match=r"source\.json: 7 masks here were written with threshold=0\.1 \(now 0\.5\)"):
        compute_silhouettes(index, "learned", progress=False, ckpt_path=str(head))  # would mix two thresholds


def test_frame_statistics_masks_are_each_frames_own(tmp_path, untrained, one_thread):
    """``norm_stats=frame``: the masks are the head's probabilities with the encoder's BatchNorms
    normalised by the frame's own views (one frame per pass, however ``batch_size`` groups views),
    recorded in the manifest; an unknown value is refused before anything is written."""
    head, _ = untrained
    index = toy_dataset(tmp_path)
    with pytest.raises(ConfigError, match="source=learned: options.norm_stats must be one of running, frame"):
        compute_silhouettes(index, "learned", progress=False, ckpt_path=str(head), norm_stats="batch")
    assert not (tmp_path / "silhouettes" / "learned").exists()
    compute_silhouettes(index, "learned", batch_size=3, progress=False, ckpt_path=str(head), threshold=0.1, norm_stats="frame")
    manifest = json.loads((tmp_path / "silhouettes" / "learned" / "source.json").read_text())
    assert manifest["options"]["norm_stats"] == "frame"
    net = DetectorLitModule.load_from_checkpoint(head, map_location="cpu").net.eval()
    net.use_frame_statistics()
    for frame in (0, 3):
        images = MultiviewFrames(index, [frame], (48, 64), TargetSpec(TINY_BEV))[0]["images"]
        with torch.no_grad():
            expected = net.segment(images, IMG_SIZE)[:, 0].numpy() >= 0.1
        stored = np.stack([read_mask(silhouette_path(tmp_path, LAYOUT, "learned", v, frame), IMG_SIZE) > 0.5 for v in range(2)])
        assert (stored == expected).mean() > 0.999


def test_bad_checkpoints_are_one_line_errors_naming_the_file(tmp_path, untrained):
    _, plain = untrained
    index = toy_dataset(tmp_path, frames=1)
    broken = tmp_path / "broken.ckpt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="source=learned needs options.ckpt_path"):
        compute_silhouettes(index, "learned", progress=False)
    cases = {tmp_path / "missing.ckpt": "no such checkpoint file", plain: "has no silhouette head", broken: "not a readable pvhdet checkpoint"}
    for path, problem in cases.items():
        with pytest.raises(CheckpointError, match=problem) as err:
            compute_silhouettes(index, "learned", progress=False, ckpt_path=str(path))
        assert str(err.value).startswith(str(path)) and "\n" not in str(err.value)
    assert not (tmp_path / "silhouettes" / "learned").exists()  # refused before anything was written


@pytest.mark.slow
def test_a_short_training_run_raises_the_learned_masks_iou(tmp_path, one_thread):
    """40 Adam steps of the mask loss alone on 8 frames of the toy rig (input 96 x 128): the
    learned source's masks of the 4 held-out frames, scored against the exact masks, go from
    the untrained head's IoU (about 0) to at least 0.3."""
    index = toy_dataset(tmp_path / "toy", frames=12)
    torch.manual_seed(0)
    module = module_for([*HEAD, "data.input_size=[96,128]"])
    before = save_checkpoint(module, tmp_path / "before.ckpt")
    train = MultiviewFrames(index, index.frames[:8], (96, 128), TargetSpec(TINY_BEV), mask_targets="rendered")
    samples = [train[i] for i in range(len(train))]
    optimizer = torch.optim.Adam(module.net.parameters(), lr=3e-3)
    for step in range(40):
        sample = samples[step % len(samples)]
        logits = module.net.silhouette_head(module.net.encoder(sample["images"]))
        loss = silhouette_loss(logits, sample["target_img_silhouette"])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    after = save_checkpoint(module, tmp_path / "after.ckpt")
    held_out = index.frames[8:]
    truth = read_source_masks(index, "rendered", held_out)
    scores = []
    for ckpt in (before, after):
        shutil.rmtree(tmp_path / "toy" / "silhouettes" / "learned", ignore_errors=True)
        compute_silhouettes(index, "learned", progress=False, ckpt_path=str(ckpt))
        scores.append(iou_scores(read_source_masks(index, "learned", held_out), truth, held_out, 2)["iou_pooled"])
    assert scores[1] > max(0.3, scores[0] + 0.25), scores


def test_a_checkpoint_without_the_upsample_option_loads_as_the_stride_4_head(tmp_path, untrained):
    """Checkpoints written before ``model.silhouette_upsample`` existed store no such option: they
    load as the head they are (one value per encoder pixel)."""
    head, _ = untrained
    checkpoint = torch.load(head, map_location="cpu", weights_only=True)
    assert checkpoint["hyper_parameters"]["net"].pop("silhouette_upsample") == 1
    torch.save(checkpoint, tmp_path / "older.ckpt")
    net, input_size = load_segmenter(tmp_path / "older.ckpt")
    assert net.silhouette_stride == net.image_stride == 4 and input_size == (48, 64)
    images = torch.rand(2, 3, 48, 64)
    with torch.no_grad():
        torch.testing.assert_close(net.segment(images), load_segmenter(head)[0].segment(images))
