"""The per-frame sample: view-consistent augmentation (crops, world shift), targets, and read-back of synthetic data."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pvhdet.data.augment import Augmentation
from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.formats import WILDTRACK, load_index, resolve_layout
from pvhdet.geometry import project_points
from pvhdet.simulator import synthesize


@pytest.fixture(scope="module")
def wild_synth(tmp_path_factory):
    """Three frames of the synthetic Wildtrack rig at image_scale 0.25."""
    out = tmp_path_factory.mktemp("synth") / "wild"
    synthesize("wildtrack", out, frames=3, image_scale=0.25, workers=1, progress=False)
    return out


def test_synthetic_dataset_reads_through_both_layouts(wild_synth):
    public = load_index(wild_synth, WILDTRACK)
    generic = load_index(wild_synth, resolve_layout(wild_synth, "generic"))
    assert public.frames == generic.frames == [0, 5, 10]
    assert public.image_size == (270, 480)
    np.testing.assert_allclose(public.cameras[3].pix_T_world, generic.cameras[3].pix_T_world)


def feet_in_view(sample, v):
    """Projected ground points (network pixels) of the people, and which are in front and inside."""
    xy = sample["world_xy"][sample["world_mask"]].double()
    xyz = torch.cat([xy, torch.zeros(len(xy), 1, dtype=torch.float64)], 1)
    uv, w = project_points(sample["K"][v].double() @ sample["cam_T_world"][v].double(), xyz)
    H, W = sample["images"].shape[-2:]
    inside = (w > 0) & (uv[:, 0] >= 1) & (uv[:, 0] < W - 1) & (uv[:, 1] >= 1) & (uv[:, 1] < H - 1)
    return uv, inside


def test_augmented_views_stay_consistent_with_their_cameras(wild_synth):
    """After random resize/crop, each projected foot lands on the person's transformed silhouette,
    and the foot-target heatmap peaks there too: images, masks, targets and K moved together."""
    index = load_index(wild_synth, WILDTRACK)
    spec = TargetSpec(WILDTRACK.grid.with_cell(0.2), image_stride=4)
    ds = MultiviewFrames(index, index.frames, (144, 256), spec, Augmentation((0.8, 1.2)), silhouette_source="rendered")
    torch.manual_seed(3)
    hits, total, peak_err = 0, 0, []
    for i in range(len(ds)):
        sample = ds[i]
        for v in range(index.num_views):
            uv, inside = feet_in_view(sample, v)
            sil = sample["silhouettes"][v, 0]
            foot_map = sample["target_img_foot"][v, 0]
            for (u, y), ok in zip(uv.numpy(), inside.numpy()):
                if not ok:
                    continue
                r, c = int(round(y)), int(round(u))
                patch = sil[max(r - 3, 0) : r + 2, max(c - 2, 0) : c + 3]  # feet are at the bottom of the mask
                total += 1
                hits += bool(patch.max() > 0.5)
                fr, fc = (y + 0.5) / 4 - 0.5, (u + 0.5) / 4 - 0.5
                win = foot_map[max(int(fr) - 2, 0) : int(fr) + 3, max(int(fc) - 2, 0) : int(fc) + 3]
                peak_err.append(1.0 - float(win.max()))
    assert total > 50
    assert hits / total > 0.8, (hits, total)  # some feet are hidden by occluders or other people
    assert np.median(peak_err) < 0.2  # a foot target peak (1.0) sits within a feature pixel or two


def test_world_shift_moves_targets_and_cameras_together(wild_synth):
    """One shift per sample: every person moves by the same -c (|c| within the range), and the
    shifted cameras still see each shifted foot on its silhouette; an evaluation sample is unshifted."""
    index = load_index(wild_synth, WILDTRACK)
    spec = TargetSpec(WILDTRACK.grid.with_cell(0.2), image_stride=4)
    aug = Augmentation((1.0, 1.0), world_shift_m=0.5)
    shifted = MultiviewFrames(index, index.frames, (144, 256), spec, aug, silhouette_source="rendered")
    offsets = []
    for i in range(len(shifted)):
        a = shifted[(i, 0)]
        xy = index.annotation(index.frames[i]).xy  # N x 2, unshifted
        moved = a["world_xy"][a["world_mask"]].double().numpy()  # M x 2 (people shifted off the grid are gone)
        d = xy[:, None] - moved[None]  # N x M x 2 candidate shifts
        # the shift c is the one displacement every shifted person shares with some annotated one
        c = next(c for c in d[:, 0] if all((np.abs(d[:, j] - c).max(1) < 1e-5).any() for j in range(len(moved))))
        assert len(moved) > 10 and np.abs(c).max() <= 0.5
        offsets.append(torch.from_numpy(c))
        hits = total = 0
        for v in range(index.num_views):
            uv, inside = feet_in_view(a, v)
            for (u, y), ok in zip(uv.numpy(), inside.numpy()):
                if ok:
                    patch = a["silhouettes"][v, 0, max(int(round(y)) - 3, 0) : int(round(y)) + 2, max(int(round(u)) - 2, 0) : int(round(u)) + 3]
                    total, hits = total + 1, hits + bool(patch.max() > 0.5)
        assert total > 20 and hits / total > 0.8, (hits, total)
    assert torch.stack(offsets).abs().max() > 0.05  # the samples really were shifted, differently
    assert not torch.allclose(offsets[0], offsets[1])


def test_bev_targets_match_positions(wild_synth):
    index = load_index(wild_synth, WILDTRACK)
    bev = WILDTRACK.grid.with_cell(0.2)
    ds = MultiviewFrames(index, index.frames, (144, 256), TargetSpec(bev))
    sample = ds[1]
    ann = index.annotation(5)
    n = int(sample["world_mask"].sum())
    assert n == len(ann)
    peaks = set(map(tuple, torch.nonzero(sample["target_center"][0] == 1.0).tolist()))
    cells = {(int(np.floor((y + 9.0) / 0.2)), int(np.floor((x + 3.0) / 0.2))) for x, y in ann.xy}
    assert peaks == cells
    assert sample["images"].shape == (7, 3, 144, 256) and sample["images"].dtype == torch.float32
