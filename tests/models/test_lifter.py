"""The lifter against the naive grid_sample reference, and the validity rules (depth sign, padding, blind cameras)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pvhdet.data.augment import ViewTransform
from pvhdet.geometry import Camera, VoxelGrid
from pvhdet.models.lifter import FeaturePullingLifter, GroundHomographyLifter, build_plan
from pvhdet.models.naive_lift import naive_lift
from pvhdet.models.occupancy import VisualHull
from tests.models.scenes import BEV, SIZE, WIDE, rig


@pytest.mark.parametrize("signs", [(1, 1, 1), (-1, -1, -1)])
def test_lifter_matches_naive_reference(signs):
    torch.manual_seed(0)
    _, P, sign = rig(signs)
    P = torch.cat([P, P.flip(1)], 0)  # B=2 with different view orders
    sign = torch.cat([sign, sign.flip(1)], 0)
    lifter = FeaturePullingLifter(VoxelGrid(WIDE, (0.0, 2.0), 3))
    feat = torch.randn(2 * 3, 5, SIZE[0] // 4, SIZE[1] // 4)
    plan = lifter.plan(P, sign, SIZE, feat.shape[-2:])
    ours = lifter(feat, plan)
    ref = naive_lift(feat.reshape(2, 3, 5, *feat.shape[-2:]), P, sign, lifter.voxels.centres(), SIZE)
    assert ours.shape == (2, 5, 3, 20, 20)
    assert plan.count.max() == 3 and (plan.count == 0).any()  # some voxels seen by all, some by none
    torch.testing.assert_close(ours, ref, atol=1e-5, rtol=1e-5)


def test_lifter_gradient_matches_reference():
    _, P, sign = rig()
    lifter = FeaturePullingLifter(VoxelGrid(WIDE, (0.0, 2.0), 2))
    feat = torch.randn(3, 4, 16, 24, requires_grad=True)
    lifter(feat, lifter.plan(P, sign, SIZE, (16, 24))).square().sum().backward()
    feat2 = feat.detach().clone().requires_grad_(True)
    naive_lift(feat2.reshape(1, 3, 4, 16, 24), P, sign, lifter.voxels.centres(), SIZE).square().sum().backward()
    torch.testing.assert_close(feat.grad, feat2.grad, atol=1e-5, rtol=1e-4)


def test_ground_homography_is_z0_warp():
    _cams, P, sign = rig()
    lifter = GroundHomographyLifter(VoxelGrid(WIDE, (0.0, 2.0), 4))
    assert lifter.nz == 1 and float(lifter.voxels.centres()[..., 2].abs().max()) == 0.0
    feat = torch.randn(3, 2, 16, 24)
    out = lifter(feat, lifter.plan(P, sign, SIZE, (16, 24)))
    ref = naive_lift(feat[None], P, sign, lifter.voxels.centres(), SIZE)
    torch.testing.assert_close(out, ref, atol=1e-5, rtol=1e-5)


def test_plan_cache_reused_only_for_same_cameras():
    _, P, sign = rig()
    lifter = FeaturePullingLifter(VoxelGrid(BEV, (0.0, 2.0), 2))
    a = lifter.plan(P, sign, SIZE, (16, 24))
    assert lifter.plan(P.clone(), sign, SIZE, (16, 24)) is a
    assert lifter.plan(P * 1.01, sign, SIZE, (16, 24)) is not a


@pytest.mark.parametrize("sign", [1, -1])
def test_voxel_behind_the_camera_is_invalid_even_if_it_projects_inside(sign):
    """A point straight behind a camera projects onto the principal point; only the depth-sign
    test can reject it, for either calibration convention."""
    cam = Camera.look_at("c", (0.0, 0.0, 1.5), (10.0, 0.0, 0.0), 60.0, SIZE, sign)
    fwd = np.array([10.0, 0.0, -1.5]) / np.linalg.norm([10.0, 0.0, -1.5])
    behind, ahead = np.array([0.0, 0.0, 1.5]) - 5 * fwd, np.array([0.0, 0.0, 1.5]) + 5 * fwd
    uv, _ = cam.project(np.stack([behind, ahead]))
    assert (np.abs(uv - [(SIZE[1] - 1) / 2, (SIZE[0] - 1) / 2]) < 1e-6).all()  # both on the principal point
    xyz = torch.tensor(np.stack([behind, ahead]), dtype=torch.float32)
    P = torch.tensor(cam.pix_T_world, dtype=torch.float32)[None, None]
    plan = build_plan(xyz, P, torch.full((1, 1), float(sign)), SIZE, (16, 24), (1, 1, 2))
    assert plan.count.tolist() == [0, 1]


def test_a_camera_that_sees_nothing_is_reported_and_the_others_still_lift():
    _cams, P, sign = rig()
    away = Camera.look_at("away", (10.0, 0.0, 2.5), (20.0, 0.0, 0.8), 60.0, SIZE)  # the grid is behind it
    P4 = torch.cat([P, torch.tensor(away.pix_T_world, dtype=torch.float32)[None, None]], 1)
    sign4 = torch.cat([sign, torch.ones(1, 1)], 1)
    lifter = FeaturePullingLifter(VoxelGrid(BEV, (0.0, 2.0), 2), cache_plans=False)
    feat = torch.randn(4, 3, 16, 24)
    with pytest.warns(UserWarning, match=r"view\(s\) \[3\] see none of the 800 voxels"):
        four = lifter(feat, lifter.plan(P4, sign4, SIZE, (16, 24)))
    three = lifter(feat[:3], lifter.plan(P, sign, SIZE, (16, 24)))
    torch.testing.assert_close(four, three)


def test_zero_padding_is_not_a_valid_view():
    """View 0 is resized to 0.75 and centred in zero padding (augmentation with scale < 1). A voxel
    that projects into that padding is not seen by view 0: its valid-view count drops by one and
    its hull and features are those of the other views alone, as if view 0 were absent."""
    cams, _, _ = rig()
    tf = ViewTransform(resized=(48, 72), x0=-12, y0=-8, out=SIZE)
    canvas = tf.apply_image(np.ones((*SIZE, 1), np.float32))  # 1 on content, 0 on padding
    u0, v0, u1, v1 = tf.content_box()
    rows, cols = np.nonzero(canvas[..., 0] if canvas.ndim == 3 else canvas)
    assert (cols.min() - 0.5, rows.min() - 0.5, cols.max() + 0.5, rows.max() + 0.5) == (u0, v0, u1, v1)
    cams = [tf.apply_camera(cams[0]), *cams[1:]]
    P = torch.tensor(np.stack([c.pix_T_world for c in cams]), dtype=torch.float32)[None]
    sign = torch.ones(1, 3)
    content = torch.tensor([[tf.content_box(), *[(-0.5, -0.5, SIZE[1] - 0.5, SIZE[0] - 0.5)] * 2]])
    lifter = FeaturePullingLifter(VoxelGrid(WIDE, (0.0, 2.0), 3), cache_plans=False)
    padded = lifter.plan(P, sign, SIZE, (16, 24), content)
    whole = lifter.plan(P, sign, SIZE, (16, 24))  # the old rule: the whole 64 x 96 canvas
    others = lifter.plan(P[:, 1:], sign[:, 1:], SIZE, (16, 24))  # view 0 left out
    # voxels whose view-0 projection lands in the padding: seen by view 0 before, not now
    in_padding = whole.count - padded.count
    assert set(in_padding.unique().tolist()) == {0, 1} and int(in_padding.sum()) > 20
    moved = in_padding == 1
    assert torch.equal(padded.count[moved], others.count[moved])
    sil = torch.ones(1, 3, 1, *SIZE)
    sil[0, 0, 0] = torch.from_numpy(canvas.reshape(SIZE))  # person everywhere, padding is 0
    hull = VisualHull(blur_sigma=0.0)
    vh_padded = hull(sil, padded).reshape(-1)
    assert torch.equal(vh_padded[moved], hull(sil[:, 1:], others).reshape(-1)[moved])
    assert vh_padded[moved & (others.count > 0)].min() == 1
    assert hull(sil, whole).reshape(-1)[moved].mean() < 0.5  # the old rule carved most of them out of the hull
    feat = torch.randn(3, 4, 16, 24)
    f_padded = lifter(feat, padded).reshape(4, -1)
    torch.testing.assert_close(f_padded[:, moved], lifter(feat[1:], others).reshape(4, -1)[:, moved])
    ref = naive_lift(feat[None], P, sign, lifter.voxels.centres(), SIZE, content)  # the oracle agrees
    torch.testing.assert_close(lifter(feat, padded), ref, atol=1e-5, rtol=1e-5)
