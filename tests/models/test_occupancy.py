"""VH and PVH on a hand-built cylinder, the PVH product against a per-voxel loop, soft-mask halos."""

from __future__ import annotations

import numpy as np
import torch

from pvhdet.geometry import VoxelGrid
from pvhdet.models.lifter import FeaturePullingLifter
from pvhdet.models.occupancy import ProbabilisticVisualHull, VisualHull, per_view_samples
from tests.models.scenes import BEV, SIZE, WIDE, rig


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
    lifter = FeaturePullingLifter(VoxelGrid(BEV, (0.0, 2.0), 4))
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
    _cams, P, sign = rig()
    lifter = FeaturePullingLifter(VoxelGrid(WIDE, (0.0, 2.0), 3))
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


def test_faint_soft_halo_does_not_widen_the_hull():
    """Soft masks (Mask R-CNN probabilities) are binarised before the blur: a box-shaped 0.1 halo
    around the person leaves the visual hull as it is; counting every non-zero pixel would not."""
    cams, P, sign = rig()
    lifter = FeaturePullingLifter(VoxelGrid(BEV, (0.0, 2.0), 4))
    plan = lifter.plan(P, sign, SIZE, (16, 24))
    clean = cylinder_silhouettes(cams, (0.3, -0.1), 0.35, 1.8)
    halo = clean.clone()
    for v in range(3):
        rows, cols = torch.nonzero(clean[0, v, 0], as_tuple=True)
        box = halo[0, v, 0, max(int(rows.min()) - 12, 0) : int(rows.max()) + 13, max(int(cols.min()) - 12, 0) : int(cols.max()) + 13]
        box.clamp_(min=0.1)
    vh_clean = VisualHull()(clean, plan)
    assert torch.equal(VisualHull()(halo, plan), vh_clean)
    torch.testing.assert_close(ProbabilisticVisualHull()(halo, plan), ProbabilisticVisualHull()(clean, plan))
    assert VisualHull(mask_threshold=0.0)(halo, plan).sum() > 1.5 * vh_clean.sum()  # "> 0" keeps the halo


def test_min_views_drops_voxels_only_one_camera_sees():
    """With every silhouette full, the hull is every seen voxel; min_views=2 keeps only those at
    least two cameras see (the phantom cones of a single view are gone), and PVH follows it."""
    _, P, sign = rig()
    plan = FeaturePullingLifter(VoxelGrid(WIDE, (0.0, 2.0), 3)).plan(P, sign, SIZE, (16, 24))
    sil = torch.ones(1, 3, 1, *SIZE)
    count = plan.count.reshape(-1)
    assert (count == 1).any() and (count >= 2).any()
    assert torch.equal(VisualHull(blur_sigma=0.0)(sil, plan).reshape(-1), (count >= 1).float())
    assert torch.equal(VisualHull(blur_sigma=0.0, min_views=2)(sil, plan).reshape(-1), (count >= 2).float())
    pvh = ProbabilisticVisualHull(blur_sigma=0.0, min_views=2)(sil, plan).reshape(-1)
    assert pvh[count == 1].max() == 0 and pvh[count >= 2].min() > 0  # < 1 only where bilinear corners leave the image


def test_pvh_under_bf16_autocast_equals_its_fp32_volume():
    # The silhouette table is built in fp32 even inside autocast (a one-channel blur is slow in
    # bf16 on CPUs), so a bf16-mixed run gets the fp32 hull, not a rounded one.
    cams, P, sign = rig()
    lifter = FeaturePullingLifter(VoxelGrid(BEV, (0.0, 2.0), 4))
    plan = lifter.plan(P, sign, SIZE, (16, 24))
    sil = cylinder_silhouettes(cams, (0.3, -0.1), 0.35, 1.8)
    pvh = ProbabilisticVisualHull(blur_sigma=1.0)
    with torch.no_grad():
        fp32 = pvh(sil, plan)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            mixed = pvh(sil, plan)
    assert mixed.dtype == torch.float32 and fp32.max() > 0.2
    torch.testing.assert_close(mixed, fp32, rtol=0, atol=0)
