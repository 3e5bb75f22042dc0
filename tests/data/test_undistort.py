"""Lens distortion: read with the calibrations, removed once per camera with OpenCV's remap maps.

The reference is OpenCV's own forward model (``cv2.projectPoints`` with the coefficients): a raw,
distorted image is drawn with a blob where that model puts each foot; after pvhdet undistorts the
image, the blob must sit where pvhdet's *pinhole* camera (same K) projects the foot.
"""

from __future__ import annotations

import shutil
from dataclasses import replace

import cv2
import numpy as np
import pytest
import yaml

from pvhdet.data.check import check_dataset
from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.formats import WILDTRACK, FrameAnnotation, Layout, load_index, read_camera, read_rig, write_annotation, write_camera
from pvhdet.data.undistort import Undistorter, max_displacement, undistort_boxes, undistort_pixels
from pvhdet.errors import DatasetError
from pvhdet.geometry import Camera, WorldGrid
from tests.conftest import shared_dataset

SIZE = (352, 640)  # (H, W) calibration
DIST = np.array([-0.32, 0.12, 0.0015, -0.002, -0.02])  # k1 k2 p1 p2 k3: strong barrel, like a wide lens
STILLS = "real_frames/wildtrack_calibration_stills_pierrebaque"


def distorted_camera() -> Camera:
    cam = Camera.look_at("Cam1", (-6.0, -7.0, 5.0), (4.0, 4.0, 0.0), focal=420.0, size=SIZE)
    return replace(cam, dist=DIST)


def feet() -> np.ndarray:
    """Ground points N x 3 spread over the view, corners included."""
    x, y = np.meshgrid(np.linspace(-1.0, 9.0, 6), np.linspace(-1.0, 9.0, 6))
    return np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)


def opencv_pixels(cam: Camera, xyz: np.ndarray) -> np.ndarray:
    """Where OpenCV's distortion model puts ``xyz`` in the raw image (the independent reference)."""
    uv, _ = cv2.projectPoints(xyz, cv2.Rodrigues(cam.R)[0], cam.t, cam.K, cam.dist)
    return uv.reshape(-1, 2)


def blob_image(uv: np.ndarray, size: tuple[int, int], sigma: float = 1.5) -> np.ndarray:
    """float32 H x W with a Gaussian blob at each (sub-pixel) point of ``uv``."""
    H, W = size
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    out = np.zeros(size)
    for x, y in uv:
        out += np.exp(-((u - x) ** 2 + (v - y) ** 2) / (2 * sigma**2))
    return out.astype(np.float32)


def blob_centre(image: np.ndarray, near: np.ndarray, radius: int = 10) -> np.ndarray:
    """Intensity centroid of ``image`` in the window around ``near``."""
    x0, y0 = int(round(near[0])) - radius, int(round(near[1])) - radius
    win = image[max(y0, 0) : y0 + 2 * radius + 1, max(x0, 0) : x0 + 2 * radius + 1].astype(np.float64)
    v, u = np.mgrid[0 : win.shape[0], 0 : win.shape[1]]
    return np.array([(u * win).sum() / win.sum() + max(x0, 0), (v * win).sum() / win.sum() + max(y0, 0)])


def visible(cam: Camera, uv: np.ndarray, margin: int = 12) -> np.ndarray:
    H, W = cam.image_size
    return (uv[:, 0] > margin) & (uv[:, 0] < W - 1 - margin) & (uv[:, 1] > margin) & (uv[:, 1] < H - 1 - margin)


@pytest.mark.parametrize("stored", [SIZE, (176, 320)])  # at the calibration size and at half of it
def test_feet_in_the_undistorted_image_land_within_1px_of_the_pinhole_projection(stored):
    cam = distorted_camera()
    scale = stored[1] / SIZE[1]
    raw_uv = (opencv_pixels(cam, feet()) + 0.5) * scale - 0.5  # raw pixels of the stored image
    pin_uv = cam.resized(*stored).project(feet())[0]  # pvhdet's pinhole camera of the stored undistorted image
    keep = visible(cam.resized(*stored), raw_uv) & visible(cam.resized(*stored), pin_uv)
    assert keep.sum() >= 12
    assert np.abs(raw_uv[keep] - pin_uv[keep]).max() > 5  # the distortion matters here
    undistorter = Undistorter([cam])
    found = np.array([blob_centre(undistorter.image(0, blob_image(r[None], stored)), p) for r, p in zip(raw_uv[keep], pin_uv[keep])])
    err = np.linalg.norm(found - pin_uv[keep], axis=1)
    assert err.max() < 1.0, err


def test_points_and_boxes_undistort_to_the_pinhole_projection():
    cam = distorted_camera()
    raw = opencv_pixels(cam, feet())
    pin = cam.project(feet())[0]
    assert np.abs(undistort_pixels(cam, raw) - pin).max() < 0.01
    boxes = np.c_[raw[:, 0] - 10, raw[:, 1] - 60, raw[:, 0] + 10, raw[:, 1]]  # foot at the bottom centre
    und = undistort_boxes(cam, np.vstack([boxes, np.full((1, 4), np.nan)]))
    foot = np.c_[(und[:-1, 0] + und[:-1, 2]) / 2, und[:-1, 3]]
    keep = visible(cam, pin, margin=40)
    assert np.linalg.norm(foot[keep] - pin[keep], axis=1).max() < 1.0
    assert np.isnan(und[-1]).all()
    assert max_displacement(cam) > 20 and max_displacement(cam.undistorted()) == 0.0


@pytest.mark.parametrize("stored", [SIZE, (176, 320)])
def test_distorting_puts_a_blob_of_the_undistorted_image_back_where_opencv_draws_it(stored):
    """The way back (masks computed on undistorted images, stored in raw pixels): a blob at the
    pinhole projection of a foot lands, after ``distort``, where OpenCV's distortion model puts
    that foot in the raw image."""
    cam = distorted_camera()
    scale = stored[1] / SIZE[1]
    raw_uv = (opencv_pixels(cam, feet()) + 0.5) * scale - 0.5
    pin_uv = cam.resized(*stored).project(feet())[0]
    keep = visible(cam.resized(*stored), raw_uv) & visible(cam.resized(*stored), pin_uv)
    undistorter = Undistorter([cam])
    found = np.array([blob_centre(undistorter.distort(0, blob_image(p[None], stored)), r) for r, p in zip(raw_uv[keep], pin_uv[keep])])
    err = np.linalg.norm(found - raw_uv[keep], axis=1)
    assert err.max() < 1.0, err
    image = np.arange(SIZE[0] * SIZE[1], dtype=np.uint8).reshape(SIZE)
    assert Undistorter([cam.undistorted()]).distort(0, image) is image


def test_cameras_without_distortion_pass_images_through():
    cam = distorted_camera().undistorted()
    image = np.arange(SIZE[0] * SIZE[1], dtype=np.uint8).reshape(SIZE)
    assert Undistorter([cam]).image(0, image) is image


def toy_layout(**kw) -> Layout:
    return Layout(
        name="toy",
        camera_names=("Cam1",),
        image_dirs=("C1",),
        grid=WorldGrid(origin=(-1.0, -1.0), cell=0.05, nx=200, ny=200),
        calibration_size=SIZE,
        **kw,
    )


def test_distortion_round_trips_through_the_calibration_files(tmp_path):
    cam = distorted_camera()
    layout = toy_layout()
    write_camera(tmp_path, layout, cam)
    back = read_camera(tmp_path, layout, 0)
    storage = cv2.FileStorage(str(tmp_path / "calibrations" / "intrinsic" / "intr_Cam1.xml"), cv2.FILE_STORAGE_READ)
    np.testing.assert_allclose(storage.getNode("distortion_coefficients").mat().ravel(), DIST)
    storage.release()
    np.testing.assert_allclose(back.dist, DIST)
    np.testing.assert_allclose(back.K, cam.K)


def test_a_malformed_distortion_node_is_one_line_naming_the_file(tmp_path):
    write_camera(tmp_path, toy_layout(), distorted_camera())
    intr = tmp_path / "calibrations" / "intrinsic" / "intr_Cam1.xml"
    text = intr.read_text()
    start = text.index("<distortion_coefficients")
    intr.write_text(text[:start] + "<distortion_coefficients>0.1 0.2 0.3</distortion_coefficients></opencv_storage>\n")
    with pytest.raises(DatasetError, match=r"intr_Cam1\.xml: <distortion_coefficients> has 3 numbers, expected one of 4, 5, 8, 12, 14"):
        read_camera(tmp_path, toy_layout(), 0)


def test_the_dataset_reader_undistorts_images_and_boxes(tmp_path):
    """A dataset whose raw images and boxes are distorted: the sample's images show each foot where
    the sample's (pinhole) K projects it, and its foot heatmap peaks there."""
    cam = distorted_camera()
    layout = toy_layout(depth_sign=1)
    write_camera(tmp_path, layout, cam)
    layout.to_yaml(tmp_path / "dataset.yaml")
    candidates = feet()
    raw_all, pin_all = opencv_pixels(cam, candidates), cam.project(candidates)[0]
    inside = visible(cam, raw_all, margin=60) & visible(cam, pin_all, margin=60)
    shift = np.where(inside, np.linalg.norm(raw_all - pin_all, axis=1), -1)
    ground = candidates[np.argsort(shift)[-3:]]  # the three visible feet that distortion moves most
    xy = ground[:, :2]
    raw = opencv_pixels(cam, ground)
    image = (255 * np.clip(blob_image(raw, SIZE, sigma=2.0), 0, 1)).astype(np.uint8)
    (tmp_path / "Image_subsets" / "C1").mkdir(parents=True)
    cv2.imwrite(str(tmp_path / "Image_subsets" / "C1" / "00000000.png"), np.dstack([image] * 3))
    (tmp_path / "annotations_positions").mkdir()
    boxes = np.c_[raw[:, 0] - 8, raw[:, 1] - 50, raw[:, 0] + 8, raw[:, 1]][:, None]  # N x 1 x 4, foot at the bottom centre
    pos = layout.grid.position_id_from_world(xy)
    write_annotation(
        tmp_path / "annotations_positions" / "00000000.json",
        FrameAnnotation(0, np.arange(len(xy)), pos, xy, boxes),
    )
    index = load_index(tmp_path, layout)
    assert index.cameras[0].distorted
    frames = MultiviewFrames(index, [0], SIZE, TargetSpec(bev=layout.grid.with_cell(0.5), image_stride=1))
    sample = frames[0]
    K = sample["K"][0].double().numpy()
    uv_h = (K @ (cam.R @ ground.T + cam.t[:, None])).T
    pin = uv_h[:, :2] / uv_h[:, 2:]
    shown = sample["images"][0, 0].numpy()
    found = np.array([blob_centre(shown, p) for p in pin])
    assert np.linalg.norm(found - pin, axis=1).max() < 1.0
    assert np.linalg.norm(pin - raw, axis=1).max() > 5  # the undistortion moved them
    foot = sample["target_img_foot"][0, 0]
    for p in pin:
        u, v = int(round(p[0])), int(round(p[1]))
        assert foot[v, u] > 0.5, (p, foot[v - 2 : v + 3, u - 2 : u + 3])
    report = check_dataset(tmp_path, layout)
    assert report.cameras[0].median_px < 1.0  # boxes drawn on the raw image agree once undistorted
    assert report.cameras[0].distortion == pytest.approx(tuple(DIST)) and "up to" in report.table()


def stills_rig(tmp_path):
    """The real Wildtrack calibration stills as a rig folder: their original, distorted intrinsics."""
    src = shared_dataset(STILLS)
    shutil.copytree(src / "calibrations", tmp_path / "calibrations")
    replace(WILDTRACK, intrinsic_dir="intrinsic_original").to_yaml(tmp_path / "dataset.yaml")
    return src


def test_real_wildtrack_stills_read_their_distortion_and_undistort_consistently(tmp_path):
    """The real distorted Wildtrack stills with their original intrinsics: every camera's
    coefficients are read (as OpenCV reads them), and pvhdet's once-per-camera maps undistort the
    real still as OpenCV's whole-image ``cv2.undistort`` does with K kept."""
    src = stills_rig(tmp_path)
    _, cameras = read_rig(tmp_path)
    spec = yaml.safe_load((tmp_path / "dataset.yaml").read_text())
    assert spec["intrinsic_dir"] == "intrinsic_original"
    for cam in cameras:
        storage = cv2.FileStorage(str(tmp_path / "calibrations" / "intrinsic_original" / f"intr_{cam.name}.xml"), cv2.FILE_STORAGE_READ)
        np.testing.assert_allclose(cam.dist, storage.getNode("distortion_coefficients").mat().ravel())
        storage.release()
        assert cam.distorted and max_displacement(cam) > 10
    cam = cameras[0]  # CVLab1
    raw = cv2.imread(str(src / "images_original_distorted" / "C1.png"), cv2.IMREAD_GRAYSCALE)
    und = Undistorter([cam]).image(0, raw)
    ref = cv2.undistort(raw, cam.K, cam.dist, None, cam.K)  # OpenCV's whole-image path, K kept
    assert np.abs(und.astype(int) - ref.astype(int)).mean() < 1.0
    assert np.abs(und.astype(int) - raw.astype(int)).mean() > 5  # and it changes the picture
