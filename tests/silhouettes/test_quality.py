"""Silhouette quality: IoU and box coverage on hand-worked masks, and through `pvhdet data-check source=`."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from pvhdet.commands import data_check
from pvhdet.data.formats import load_index
from pvhdet.data.masks import silhouette_path, write_mask_atomic
from pvhdet.silhouettes import compute_silhouettes
from pvhdet.silhouettes.quality import box_coverage, iou_scores, quality_table, read_source_masks
from tests.helpers import CONF
from tests.toy_rig import LAYOUT, build_dataset


def test_iou_scores_by_hand():
    """View 0: frame 0 predicts 2 of 4 true pixels (IoU 1/2), frame 1 is empty on both sides;
    view 1: frame 0 exact (4/4), frame 1 one false pixel (0/1). Pooled: view 0 2/4, view 1 4/5."""
    truth, predicted = {}, {}
    square = np.zeros((4, 4), bool)
    square[:2, :2] = True
    half = square.copy()
    half[1] = False
    empty = np.zeros((4, 4), bool)
    one = empty.copy()
    one[3, 3] = True
    truth.update({(0, 0): square, (0, 1): empty, (1, 0): square, (1, 1): empty})
    predicted.update({(0, 0): half, (0, 1): empty, (1, 0): square, (1, 1): one})
    scores = iou_scores(predicted, truth, [0, 1], 2)
    assert scores["iou_pooled_per_camera"] == [0.5, 0.8]
    assert scores["iou_pooled"] == pytest.approx(0.65)
    assert scores["iou_per_image"] == pytest.approx((0.5 + 1.0 + 0.0) / 3)  # the empty pair is left out
    assert scores["iou_pooled_frames_2plus"] == 0.0  # view 0 has no person after frame 0: left out


@pytest.fixture(scope="module")
def one_person(tmp_path_factory):
    """The toy rig with one walker (no overlaps), its exact ellipse masks as ``rendered`` and the
    ``boxes`` source: an ellipse inscribed in its box covers pi / 4 of it."""
    root = tmp_path_factory.mktemp("quality")
    for (v, f), mask in build_dataset(root, frames=3, people=1, seed=1).items():
        write_mask_atomic(silhouette_path(root, LAYOUT, "rendered", v, f), mask.astype(np.uint8) * 255)
    index = load_index(root, LAYOUT)
    compute_silhouettes(index, "boxes", progress=False)
    return index


def test_an_inscribed_ellipse_covers_a_quarter_pi_of_its_box(one_person):
    index = one_person
    ellipses = read_source_masks(index, "rendered")
    coverage = box_coverage(index, ellipses, index.frames)
    assert [c.people for c in coverage] == [3, 3]
    for c in coverage:
        assert c.mean_share == pytest.approx(math.pi / 4, abs=0.08)
        assert c.covered == 1.0 and c.in_boxes > 0.95  # the ellipses lie in their boxes (to a rounded pixel)
    assert all(c.covered == 0.0 for c in box_coverage(index, ellipses, index.frames, min_cover=0.95))
    assert all(c.mean_share == 1.0 for c in box_coverage(index, read_source_masks(index, "boxes"), index.frames))
    shifted = {key: np.roll(mask, 40, axis=1) for key, mask in ellipses.items()}  # the ellipses moved off their boxes
    assert all(c.in_boxes < 0.2 and c.covered == 0.0 for c in box_coverage(index, shifted, index.frames))
    text, numbers = quality_table(index, "boxes", "rendered")
    assert numbers["iou"]["iou_pooled"] == pytest.approx(math.pi / 4, abs=0.08)  # ellipse inside its box
    assert numbers["people"] == 6 and numbers["covered"] == 1.0 and "CamA" in text


def test_data_check_reports_the_quality_of_a_source(one_person, capsys):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("data_check", overrides=["data=generic", f"data.root={one_person.root}", "source=boxes"])
    result = data_check.main(cfg)
    out = capsys.readouterr().out
    assert result["masks"]["people"] == 6
    assert "silhouettes 'boxes'" in out and "IoU against 'rendered'" in out
    row = next(line for line in out.splitlines() if line.startswith("all"))
    assert float(row.split()[1]) == pytest.approx(math.pi / 4, abs=0.08)
