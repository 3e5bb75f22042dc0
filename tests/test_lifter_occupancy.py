"""Lifter against the naive grid_sample reference; VH/PVH on a hand-built cylinder scene."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pvhdet.geometry import Camera, WorldGrid
from pvhdet.models.lifter import FeaturePullingLifter, GroundHomographyLifter, build_plan
from pvhdet.models.occupancy import ProbabilisticVisualHull, VisualHull, per_view_samples
from pvhdet.models.reference import naive_lift

SIZE = (64, 96)  # network input H x W
BEV = WorldGrid(origin=(-2.0, -2.0), cell=0.2, nx=20, ny=20)  # all inside the cameras' ring
WIDE = WorldGrid(origin=(-6.0, -6.0), cell=0.6, nx=20, ny=20)  # reaches behind the cameras


def rig(depth_signs=(1, 1, 1)):
    cams = [
        Camera.look_at(f"c{i}", (4 * np.cos(a), 4 * np.sin(a), 2.5), (0, 0, 0.8), 60.0, SIZE, s)
        for i, (a, s) in enumerate(zip(np.deg2rad([0, 120, 240]), depth_signs))
    ]
    P = torch.tensor(np.stack([c.pix_T_world for c in cams]), dtype=torch.float32)[None]  # 1 x V x 3 x 4
    sign = torch.tensor([[c.depth_sign for c in cams]], dtype=torch.float32)
    return cams, P, sign


@pytest.mark.parametrize("signs", [(1, 1, 1), (-1, -1, -1)])
def test_lifter_matches_naive_reference(signs):
    torch.manual_seed(0)
    _, P, sign = rig(signs)
    P = torch.cat([P, P.flip(1)], 0)  # B=2 with different view orders
    sign = torch.cat([sign, sign.flip(1)], 0)
    lifter = FeaturePullingLifter(WIDE, z_range=(0.0, 2.0), nz=3)
    feat = torch.randn(2 * 3, 5, SIZE[0] // 4, SIZE[1] // 4)
    plan = lifter.plan(P, sign, SIZE, feat.shape[-2:])
    ours = lifter(feat, plan)
    ref = naive_lift(feat.reshape(2, 3, 5, *feat.shape[-2:]), P, sign, lifter.voxels.centres(), SIZE)
    assert ours.shape == (2, 5, 3, 20, 20)
    assert plan.count.max() == 3 and (plan.count == 0).any()  # some voxels seen by all, some by none
    torch.testing.assert_close(ours, ref, atol=1e-5, rtol=1e-5)


def test_lifter_gradient_matches_reference():
    _, P, sign = rig()
    lifter = FeaturePullingLifter(WIDE, nz=2)
    feat = torch.randn(3, 4, 16, 24, requires_grad=True)
    lifter(feat, lifter.plan(P, sign, SIZE, (16, 24))).square().sum().backward()
    feat2 = feat.detach().clone().requires_grad_(True)
    naive_lift(feat2.reshape(1, 3, 4, 16, 24), P, sign, lifter.voxels.centres(), SIZE).square().sum().backward()
    torch.testing.assert_close(feat.grad, feat2.grad, atol=1e-5, rtol=1e-4)


def test_ground_homography_is_z0_warp():
    cams, P, sign = rig()
    lifter = GroundHomographyLifter(WIDE)
    assert lifter.nz == 1 and float(lifter.voxels.centres()[..., 2].abs().max()) == 0.0
    feat = torch.randn(3, 2, 16, 24)
    out = lifter(feat, lifter.plan(P, sign, SIZE, (16, 24)))
    ref = naive_lift(feat[None], P, sign, lifter.voxels.centres(), SIZE)
    torch.testing.assert_close(out, ref, atol=1e-5, rtol=1e-5)


def test_plan_cache_reused_only_for_same_cameras():
    _, P, sign = rig()
    lifter = FeaturePullingLifter(BEV, nz=2)
    a = lifter.plan(P, sign, SIZE, (16, 24))
    assert lifter.plan(P.clone(), sign, SIZE, (16, 24)) is a
    assert lifter.plan(P * 1.01, sign, SIZE, (16, 24)) is not a


def cylinder_silhouettes(cams, centre_xy, radius, height, upsample=4):
    """Exact silhouettes of an upright cylinder, rasterised by dense point sampling of its volume."""
    r = np.sqrt(np.random.default_rng(0).uniform(0, 1, 60000)) * radius
    a = np.random.default_rng(1).uniform(0, 2 * np.pi, 60000)
    z = np.random.default_rng(2).uniform(0, height, 60000)
    pts = np.stack([centre_xy[0] + r * np.cos(a), centre_xy[1] + r * np.sin(a), z], 1)
    sils = []
    for c in cams:
        uv, _ = c.project(pts)
        m = np.zeros(SIZE, np.float32)
        ij = np.rint(uv).astype(int)
        ok = (ij[:, 0] >= 0) & (ij[:, 0] < SIZE[1]) & (ij[:, 1] >= 0) & (ij[:, 1] < SIZE[0])
        m[ij[ok, 1], ij[ok, 0]] = 1.0
        sils.append(m)
    return torch.tensor(np.stack(sils))[None, :, None]  # 1 x V x 1 x H x W


def test_visual_hull_and_pvh_on_cylinder():
    cams, P, sign = rig()
    lifter = FeaturePullingLifter(BEV, z_range=(0.0, 2.0), nz=4)
    plan = lifter.plan(P, sign, SIZE, (16, 24))
    sil = cylinder_silhouettes(cams, (0.3, -0.1), 0.35, 1.8)
    vh = VisualHull(blur_sigma=0.0)(sil, plan)[0, 0]
    pvh = ProbabilisticVisualHull(blur_sigma=0.0)(sil, plan)[0, 0]
    xyz = lifter.voxels.centres()
    d = torch.linalg.norm(xyz[..., :2] - torch.tensor([0.3, -0.1]), dim=-1)
    inside = (d < 0.2) & (xyz[..., 2] < 1.6)
    outside = (d > 1.0) & (plan.count.reshape(4, 20, 20) > 0)
    assert vh[inside].min() == 1 and vh[outside].max() == 0
    assert pvh[inside].min() > 0.2 and pvh[outside].max() == 0
    assert (pvh <= vh).all()


def test_pvh_is_product_of_per_view_samples_and_unseen_is_zero():
    cams, P, sign = rig()
    lifter = FeaturePullingLifter(WIDE, nz=3)
    plan = lifter.plan(P, sign, SIZE, (16, 24))
    sil = torch.rand(1, 3, 1, *SIZE) * 0.9 + 0.05  # everywhere > 0: hull == seen
    pvh = ProbabilisticVisualHull(blur_sigma=0.0)(sil, plan).reshape(-1)
    samples = per_view_samples(sil, plan, 0.0)
    expected = torch.zeros_like(pvh)
    for vox in torch.unique(plan.voxel)[:200]:  # independent per-voxel loop
        expected[vox] = samples[plan.voxel == vox].prod()
    checked = torch.unique(plan.voxel)[:200]
    torch.testing.assert_close(pvh[checked], expected[checked], rtol=1e-5, atol=1e-7)
    assert (pvh[plan.count == 0] == 0).all() and (plan.count == 0).any()
    # A voxel whose silhouette sample is 0 in one valid view leaves the hull.
    vh = VisualHull(blur_sigma=0.0)(torch.zeros_like(sil), plan)
    assert vh.max() == 0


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
    cams, P, sign = rig()
    away = Camera.look_at("away", (10.0, 0.0, 2.5), (20.0, 0.0, 0.8), 60.0, SIZE)  # the grid is behind it
    P4 = torch.cat([P, torch.tensor(away.pix_T_world, dtype=torch.float32)[None, None]], 1)
    sign4 = torch.cat([sign, torch.ones(1, 1)], 1)
    lifter = FeaturePullingLifter(BEV, nz=2, cache_plans=False)
    feat = torch.randn(4, 3, 16, 24)
    with pytest.warns(UserWarning, match=r"view\(s\) \[3\] see none of the 800 voxels"):
        four = lifter(feat, lifter.plan(P4, sign4, SIZE, (16, 24)))
    three = lifter(feat[:3], lifter.plan(P, sign, SIZE, (16, 24)))
    torch.testing.assert_close(four, three)
