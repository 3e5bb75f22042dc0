"""The detector wired from every config option runs forward and backward; channels follow the parts' declarations."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest
import torch

from pvhdet.geometry import Camera, VoxelGrid
from pvhdet.models import MultiviewDetector, build_detector, voxel_grid
from pvhdet.models.decoder import ResNetBEVDecoder
from pvhdet.models.encoder import ResNetEncoder
from pvhdet.models.fusion import MultConcatFusion, MultFusion, NoFusion
from pvhdet.models.lifter import FeaturePullingLifter
from pvhdet.models.occupancy import NoOccupancy
from tests.helpers import TINY_BEV, module_for


def tiny_batch(V=3, B=1, size=(64, 96), with_sil=True):
    cams = [
        Camera.look_at(f"c{i}", (5 * np.cos(a), 5 * np.sin(a), 3.0), (0, 0, 0.5), 70.0, size)
        for i, a in enumerate(np.linspace(0, 2 * np.pi, V, endpoint=False))
    ]
    batch = {
        "images": torch.rand(B, V, 3, *size),
        "K": torch.tensor(np.stack([c.K for c in cams]), dtype=torch.float32)[None].repeat(B, 1, 1, 1),
        "cam_T_world": torch.tensor(np.stack([c.cam_T_world for c in cams]), dtype=torch.float32)[None].repeat(B, 1, 1, 1),
        "depth_sign": torch.ones(B, V),
        "target_center": torch.zeros(B, 1, 20, 20),
        "target_offset": torch.rand(B, 8, 2),
        "target_index": torch.randint(0, 400, (B, 8)),
        "target_mask": torch.ones(B, 8, dtype=torch.bool),
        "target_img_center": torch.zeros(B, V, 1, size[0] // 4, size[1] // 4),
        "target_img_foot": torch.zeros(B, V, 1, size[0] // 4, size[1] // 4),
    }
    batch["target_center"][:, 0, 10, 10] = 1.0
    if with_sil:
        batch["silhouettes"] = (torch.rand(B, V, 1, *size) > 0.3).float()
    return batch


OPTIONS = (
    [f"encoder=resnet{d}" for d in (18, 34, 50)]
    + ["lifter=feature_pulling", "lifter=ground_homography"]
    + [f"occupancy={o}" for o in ("none", "visual_hull", "pvh")]
    + [f"fusion={f}" for f in ("none", "concat", "mult", "mult_add", "mult_concat")]
)


@pytest.mark.parametrize("option", OPTIONS)
def test_every_model_option_runs_forward_backward(option):
    extra = ["occupancy=pvh"] if option.startswith("fusion=") and option != "fusion=none" else []
    if option == "occupancy=none":
        extra = ["fusion=none"]
    module = module_for([*extra, option])
    batch = tiny_batch()
    out = module(batch)
    assert out["center"].shape == (1, 1, 20, 20) and out["offset"].shape == (1, 2, 20, 20)
    assert out["img_center"].shape == (3, 1, 16, 24)
    losses = module.criterion(out, batch)
    losses["loss"].backward()
    first = next(module.net.encoder.parameters())
    assert first.grad is not None and first.grad.abs().sum() > 0
    assert all(torch.isfinite(p.grad).all() for p in module.parameters() if p.grad is not None)
    uses_occ = "occupancy" in out
    assert uses_occ == (module.net.fusion.needs_occupancy)


def test_without_image_heads_the_bev_outputs_are_the_same_and_the_per_view_maps_are_not_computed():
    """``image_heads=False`` (predict, video, export) gives exactly the full forward's BEV outputs;
    the image heads and the silhouette head are not run (a hook on them sees no call)."""
    module = module_for(["occupancy=pvh", "fusion=mult_concat", "model.silhouette_head=true"]).eval()
    batch = tiny_batch()
    calls = []
    for head in (module.net.heads.img_center, module.net.heads.img_foot, module.net.silhouette_head):
        head.register_forward_hook(lambda mod, args, out: calls.append(type(mod).__name__))
    with torch.no_grad():
        full = module(batch)
        assert len(calls) == 3 and {"img_center", "img_foot", "img_silhouette"} <= set(full)
        calls.clear()
        bev = module(batch, image_heads=False)
    assert calls == []
    assert set(bev) == {"center", "offset", "occupancy"}
    for key in bev:
        torch.testing.assert_close(bev[key], full[key], rtol=0, atol=0)


def test_fusion_channels_follow_declarations():
    for fusion, factor, extra in [("none", 1, 0), ("concat", 1, 1), ("mult", 1, 0), ("mult_add", 1, 0), ("mult_concat", 2, 0)]:
        module = module_for([f"fusion={fusion}", "occupancy=pvh"])
        assert module.net.z_compressor.conv[0].in_channels == (8 * factor + extra) * module.net.lifter.nz


def test_occupancy_requires_silhouettes():
    module = module_for(["occupancy=pvh", "fusion=mult_concat"])
    with pytest.raises(ValueError, match="silhouettes"):
        module(tiny_batch(with_sil=False))


@pytest.mark.parametrize("occupancy,fusion", [("none", "none"), ("visual_hull", "concat"), ("pvh", "mult_concat"), ("pvh_min2", "mult_add")])
def test_builder_without_hydra_gives_the_configured_detector(occupancy, fusion):
    """build_detector(*, ...) and the Hydra configs build the same detector: same parameters and
    shapes, the same part options (pvh_min2's min_views included), and with the same weights the
    same outputs."""
    hydra_built = module_for([f"occupancy={occupancy}", f"fusion={fusion}"]).net
    built = build_detector(
        grid=voxel_grid(TINY_BEV), encoder={"out_channels": 8}, decoder={"out_channels": 8}, bev_channels=8, occupancy=occupancy, fusion=fusion
    )
    assert vars(built.occupancy).keys() == vars(hydra_built.occupancy).keys()
    assert {k: v for k, v in vars(built.occupancy).items() if not k.startswith("_")} == {
        k: v for k, v in vars(hydra_built.occupancy).items() if not k.startswith("_")
    }
    shapes = {k: v.shape for k, v in hydra_built.state_dict().items()}
    assert shapes == {k: v.shape for k, v in built.state_dict().items()}
    built.load_state_dict(hydra_built.state_dict())
    batch = tiny_batch()
    hydra_built.eval(), built.eval()
    with torch.no_grad():
        torch.testing.assert_close(built(batch)["center"], hydra_built(batch)["center"])
    with pytest.raises(ValueError, match="unknown fusion 'add'"):
        build_detector(grid=voxel_grid(TINY_BEV), fusion="add")


def test_wrong_part_combinations_are_refused_where_the_parts_are_wired():
    def parts(**changes):
        kwargs = dict(
            encoder=ResNetEncoder(18, "none", 8),
            lifter=FeaturePullingLifter(VoxelGrid(TINY_BEV, (0.0, 2.0), 2)),
            occupancy=NoOccupancy(),
            fusion=NoFusion,
            decoder=partial(ResNetBEVDecoder, out_channels=8),
            bev_channels=8,
            image_heads=True,
            head_channels=8,
            head_norm="none",
        )
        return {**kwargs, **changes}

    MultiviewDetector(**parts())  # the baseline is a valid combination
    with pytest.raises(ValueError, match="needs an occupancy volume"):
        MultiviewDetector(**parts(fusion=MultConcatFusion))
    with pytest.raises(TypeError, match=r"encoder must be a pvhdet\.models\.parts\.Encoder"):
        MultiviewDetector(**parts(encoder=torch.nn.Conv2d(3, 8, 3)))
    with pytest.raises(TypeError, match="decoder must be"):
        MultiviewDetector(**parts(decoder=lambda in_channels: torch.nn.Identity()))
    with pytest.raises(ValueError, match="1-channel occupancy"):
        MultFusion(feature_channels=8, occupancy_channels=2)


def test_the_built_model_says_what_the_data_must_serve():
    baseline = module_for(["occupancy=none", "fusion=none"]).net
    pvh = module_for(["occupancy=pvh", "fusion=mult_concat"]).net
    ignored = module_for(["occupancy=pvh", "fusion=none"]).net  # fusion=none ignores the occupancy volume
    assert (baseline.needs_silhouettes, pvh.needs_silhouettes, ignored.needs_silhouettes) == (False, True, False)
    assert pvh.image_stride == pvh.encoder.stride == 4
