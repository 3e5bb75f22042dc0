"""Geometry against independent computations: cv2.projectPoints and image resampling."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
import torch

from pvhdet.data.augment import ViewTransform
from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, read_camera
from pvhdet.geometry import Camera, VoxelGrid, project_points


@pytest.mark.parametrize("which", ["wildtrack", "multiviewx"])
def test_real_calibrations_project_like_opencv(which, wildtrack_root, multiviewx_root):
    root, layout = (wildtrack_root, WILDTRACK) if which == "wildtrack" else (multiviewx_root, MULTIVIEWX)
    pts = np.random.default_rng(0).uniform([-3, -9, 0], [25, 27, 2], size=(500, 3))
    for v in range(layout.num_views):
        cam = read_camera(root, layout, v)
        rvec = cv2.Rodrigues(cam.R)[0]
        ref, _ = cv2.projectPoints(pts, rvec, cam.t, cam.K, None)
        uv, depth = cam.project(pts)
        z = (pts @ cam.R.T + cam.t)[:, 2]
        ok = np.abs(z) > 0.5
        np.testing.assert_allclose(uv[ok], ref[ok, 0], atol=1e-3)
        np.testing.assert_array_equal(depth > 0, layout.depth_sign * z > 0)


def test_camera_units_are_metres(wildtrack_root):
    cam = read_camera(wildtrack_root, WILDTRACK, 0)  # CVLab1: centre (909.5, -584.4, 288.9) cm in SOURCE.md
    np.testing.assert_allclose(cam.centre, [9.095, -5.844, 2.889], atol=2e-3)


def random_camera(rng, size=(108, 192)) -> Camera:
    R = cv2.Rodrigues(rng.normal(size=3) * 0.1 + np.array([np.pi / 2 + 0.3, 0, 0]))[0]
    return Camera("c", np.array([[150.0, 0, 95.2], [0, 151, 54.3], [0, 0, 1]]), R, rng.normal(size=3) + np.array([0, 1, 6]), size)


@pytest.mark.parametrize("sign", [1, -1])
def test_look_at_camera_sees_its_target_upright(sign):
    centre, target, size = np.array([4.0, -3.0, 2.5]), np.array([0.5, 1.0, 0.8]), (90, 160)
    cam = Camera.look_at("c", centre, target, 120.0, size, depth_sign=sign)
    np.testing.assert_allclose(cam.centre, centre, atol=1e-12)
    np.testing.assert_allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-12)
    uv, depth = cam.project(np.stack([target, target + np.array([0.0, 0.0, 1.0])]))
    np.testing.assert_allclose(uv[0], [(160 - 1) / 2, (90 - 1) / 2], atol=1e-9)  # the target at the principal point
    assert abs(uv[1, 0] - uv[0, 0]) < 1e-9 and uv[1, 1] < uv[0, 1]  # world up is image up, no roll
    assert (depth > 0).all() and sign * (cam.R @ target + cam.t)[2] > 0  # in front, in the sign's convention
    if sign > 0:  # (the -1 camera's R = -R0 is a reflection, which Rodrigues cannot express)
        cv_uv, _ = cv2.projectPoints(target[None], cv2.Rodrigues(cam.R)[0], cam.t, cam.K, None)
        np.testing.assert_allclose(cv_uv.reshape(2), uv[0], atol=1e-6)


def test_resize_and_crop_follow_the_image():
    """A dot drawn at a world point's projection lands where the adjusted camera projects it."""
    rng = np.random.default_rng(1)
    cam = random_camera(rng)
    ray = cam.R.T @ np.linalg.solve(cam.K, [80.0, 50.0, 1.0])  # a point seen near the image centre
    X = (cam.centre + 5.0 * ray)[None]
    uv, _ = cam.project(X)
    img = np.zeros(cam.image_size, np.float32)
    cv2.circle(img, tuple(int(round(c)) for c in uv[0]), 0, 1.0, -1)  # a single pixel
    img = cv2.GaussianBlur(img, (0, 0), 2.0)
    for tf in [ViewTransform((216, 384), 10, 20, (160, 320)), ViewTransform((86, 154), -7, -5, (96, 160))]:
        out = tf.apply_image(img, interpolation=cv2.INTER_LINEAR)
        peak = np.array(np.unravel_index(np.argmax(out), out.shape)[::-1], float)
        # sub-pixel peak by centroid around the maximum
        ys, xs = np.mgrid[0 : out.shape[0], 0 : out.shape[1]]
        near = (np.abs(xs - peak[0]) <= 15) & (np.abs(ys - peak[1]) <= 15)
        c = np.array([(xs * out)[near].sum(), (ys * out)[near].sum()]) / out[near].sum()
        pred, _ = tf.apply_camera(cam).project(X)
        rounded = np.rint(uv[0])  # the dot was drawn at the rounded pixel
        expected = tf.apply_points(rounded[None], cam.image_size)[0]
        np.testing.assert_allclose(c, expected, atol=0.25)
        np.testing.assert_allclose(pred[0], tf.apply_points(uv, cam.image_size)[0], atol=1e-9)


def test_batched_projection_matches_loop():
    rng = np.random.default_rng(2)
    cams = [random_camera(rng) for _ in range(3)]
    P = torch.tensor(np.stack([c.pix_T_world for c in cams]))
    X = torch.tensor(rng.uniform(-1, 1, size=(3, 7, 3)))
    uv, _ = project_points(P, X)
    for i, c in enumerate(cams):
        ref, _ = cv2.projectPoints(X[i].numpy(), cv2.Rodrigues(c.R)[0], c.t, c.K, None)
        np.testing.assert_allclose(uv[i].numpy(), ref[:, 0], atol=1e-6)


def test_position_id_round_trip():
    grid = WILDTRACK.grid
    ids = np.array([0, 479, 480, 456826, 480 * 1440 - 1])
    xy = grid.world_from_position_id(ids)
    np.testing.assert_allclose(xy[0], [-3.0, -9.0])
    np.testing.assert_allclose(xy[1], [-3.0 + 0.025 * 479, -9.0])  # x-first numbering
    np.testing.assert_allclose(xy[2], [-3.0, -9.0 + 0.025])
    np.testing.assert_array_equal(grid.position_id_from_world(xy), ids)
    with pytest.raises(ValueError, match="positionID"):
        grid.world_from_position_id(np.array([480 * 1440]))
    mvx = MULTIVIEWX.grid.world_from_position_id(np.array([243441]))  # x = 0.025*(id % 1000)
    np.testing.assert_allclose(mvx[0], [0.025 * 441, 0.025 * 243])


def test_bev_grid_and_voxel_centres():
    bev = WILDTRACK.grid.with_cell(0.1)
    assert bev.shape == (360, 120) and bev.extent == pytest.approx((-3.0, 9.0, -9.0, 27.0))
    vox = VoxelGrid(bev, (0.0, 2.0), 4).centres()
    assert vox.shape == (4, 360, 120, 3)
    np.testing.assert_allclose(vox[0, 0, 0].numpy(), [-2.95, -8.95, 0.25], atol=1e-5)
    np.testing.assert_allclose(vox[3, 359, 119].numpy(), [8.95, 26.95, 1.75], atol=1e-5)
    cell = bev.cell_from_world(np.array([[-2.95, -8.95]]))
    np.testing.assert_allclose(cell, [[0.5, 0.5]])
