"""Readers of the real layouts, the data-check numbers, and the errors on malformed input."""

from __future__ import annotations

import json
import shutil

import cv2
import numpy as np
import pytest

from pvhdet.data.check import check_dataset
from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, Layout, load_index, read_annotation, resolve_layout
from pvhdet.errors import DatasetError


def test_wildtrack_data_check_median_under_20px(wildtrack_root):
    report = check_dataset(wildtrack_root, WILDTRACK)
    assert report.frames == 400 and len(report.cameras) == 7
    for cam in report.cameras:
        assert cam.people > 1000
        assert cam.median_px < 20, cam
    # independent spot check of one camera/frame against SOURCE.md's table (CVLab1, frame 0: 5.9 px)
    ann = report.index.annotation(0)
    cam = report.index.cameras[0]
    seen = ~np.isnan(ann.boxes[:, 0, 0])
    ref, _ = cv2.projectPoints(np.c_[ann.xy[seen], np.zeros(seen.sum())], cv2.Rodrigues(cam.R)[0], cam.t, cam.K, None)
    foot = np.c_[(ann.boxes[seen, 0, 0] + ann.boxes[seen, 0, 2]) / 2, ann.boxes[seen, 0, 3]]
    assert abs(np.median(np.linalg.norm(ref[:, 0] - foot, axis=1)) - 5.9) < 0.1


def test_multiviewx_sample_loads_and_reports_missing_frames(multiviewx_root):
    index = load_index(multiviewx_root, MULTIVIEWX)
    assert index.frames == list(range(1, 10))  # annotations 1..10, images 0..9
    assert any("frame 0" in p and "no annotation" in p for p in index.problems)
    assert any("frame 10" in p and "no image" in p for p in index.problems)
    assert index.image_size == (1080, 1920)
    assert all(c.depth_sign == -1 for c in index.cameras)
    report = check_dataset(multiviewx_root, MULTIVIEWX)
    assert all(c.median_px < 20 for c in report.cameras)


@pytest.fixture
def wild_copy(tmp_path, wildtrack_root):
    """A writable copy of the real Wildtrack fixture with 3 annotation files."""
    root = tmp_path / "wild"
    shutil.copytree(wildtrack_root / "calibrations", root / "calibrations")
    (root / "annotations_positions").mkdir(parents=True)
    for f in (0, 5, 10):
        shutil.copy(wildtrack_root / "annotations_positions" / f"{f:08d}.json", root / "annotations_positions")
    for p in root.rglob("*"):
        p.chmod(0o755 if p.is_dir() else 0o644)
    return root


def add_images(root, size=(270, 480), frames=(0, 5, 10), views=7):
    for v in range(views):
        (root / "Image_subsets" / f"C{v + 1}").mkdir(parents=True, exist_ok=True)
        for f in frames:
            cv2.imwrite(str(root / "Image_subsets" / f"C{v + 1}" / f"{f:08d}.png"), np.zeros((*size, 3), np.uint8))


def test_scaled_images_are_accepted(wild_copy):
    add_images(wild_copy)
    index = load_index(wild_copy, WILDTRACK)
    assert index.image_size == (270, 480) and index.frames == [0, 5, 10]


def expect_error(root, match, check=False, **kw):
    """The DatasetError raised by load_index (or by the full data-check when ``check``)."""
    with pytest.raises(DatasetError, match=match) as err:
        (check_dataset if check else load_index)(root, WILDTRACK, **kw)
    return err.value


def test_missing_camera_folder(wild_copy):
    add_images(wild_copy)
    shutil.rmtree(wild_copy / "Image_subsets" / "C3")
    err = expect_error(wild_copy, "camera image folder is missing")
    assert err.path.name == "C3"


def test_xml_without_camera_matrix(wild_copy):
    p = wild_copy / "calibrations" / "intrinsic_zero" / "intr_CVLab2.xml"
    p.write_text(p.read_text().replace("camera_matrix", "camera_matrx"))
    err = expect_error(wild_copy, "no <camera_matrix> node")
    assert err.path == p


def test_malformed_xml(wild_copy):
    p = wild_copy / "calibrations" / "extrinsic" / "extr_IDIAP1.xml"
    p.write_text(p.read_text()[:60])
    assert expect_error(wild_copy, "malformed XML").path == p


def test_nan_in_tvec(wild_copy):
    p = wild_copy / "calibrations" / "extrinsic" / "extr_CVLab4.xml"
    text = p.read_text()
    p.write_text(text.replace(text.split("<tvec>")[1].split()[0], "nan", 1))
    err = expect_error(wild_copy, "NaN")
    assert err.path == p and "tvec" in str(err)


def test_unknown_position_id(wild_copy):
    p = wild_copy / "annotations_positions" / "00000005.json"
    people = json.loads(p.read_text())
    people[3]["positionID"] = 480 * 1440 + 7
    p.write_text(json.dumps(people))
    err = expect_error(wild_copy, "unknown positionID", check=True)
    assert err.path == p


def test_image_size_mismatch(wild_copy):
    add_images(wild_copy)
    cv2.imwrite(str(wild_copy / "Image_subsets" / "C1" / "00000000.png"), np.zeros((300, 300, 3), np.uint8))
    err = expect_error(wild_copy, "does not match the calibration")
    assert err.path.name == "00000000.png"


def test_camera_count_mismatch_config(wild_copy):
    expect_error(wild_copy, "camera count mismatch", num_views=6)


def test_camera_count_mismatch_annotation(wild_copy):
    p = wild_copy / "annotations_positions" / "00000010.json"
    people = json.loads(p.read_text())
    people[0]["views"] = people[0]["views"][:6]
    p.write_text(json.dumps(people))
    err = expect_error(wild_copy, "camera count mismatch", check=True)
    assert err.path == p


def test_frame_with_missing_image_is_reported(wild_copy):
    add_images(wild_copy)
    (wild_copy / "Image_subsets" / "C5" / "00000005.png").unlink()
    index = load_index(wild_copy, WILDTRACK)
    assert index.frames == [0, 10]
    assert index.problems == ["frame 5: no image in C5"]


def test_generic_layout_round_trip(tmp_path, wild_copy):
    layout = Layout(**{**WILDTRACK.__dict__, "name": "mine", "depth_sign": None})
    layout.to_yaml(wild_copy / "dataset.yaml")
    back = resolve_layout(wild_copy, "generic")
    assert back == layout
    index = load_index(wild_copy, back)
    assert index.layout.depth_sign == 1 and any("inferred" in p for p in index.problems)
    ref = load_index(wild_copy, WILDTRACK)
    np.testing.assert_allclose(index.cameras[2].pix_T_world, ref.cameras[2].pix_T_world)


def test_malformed_dataset_yaml(tmp_path):
    (tmp_path / "dataset.yaml").write_text("cameras: [{name: a}]\n")
    with pytest.raises(DatasetError, match="dataset.yaml"):
        resolve_layout(tmp_path, "generic")


def test_annotation_reader_converts_minus_one_to_nan(wildtrack_root):
    ann = read_annotation(wildtrack_root / "annotations_positions" / "00000000.json", WILDTRACK, 0)
    raw = json.loads((wildtrack_root / "annotations_positions" / "00000000.json").read_text())
    assert len(ann) == len(raw) == 38
    for n, person in enumerate(raw):
        for view in person["views"]:
            v = view["viewNum"]
            if view["xmin"] == -1:
                assert np.isnan(ann.boxes[n, v]).all()
            else:
                assert ann.boxes[n, v, 3] == view["ymax"]
