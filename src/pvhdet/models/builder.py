"""Build a detector without Hydra: ``build_detector(*, bev, ...)``, keyword-only like torchvision's
model builders, parts chosen by the names of their config options."""

from __future__ import annotations

from functools import partial

from pvhdet.geometry import WorldGrid
from pvhdet.models.decoder import ResNetBEVDecoder
from pvhdet.models.detector import MultiviewDetector
from pvhdet.models.encoder import RESNET_DEPTHS, ResNetEncoder
from pvhdet.models.fusion import ConcatFusion, MultAddFusion, MultConcatFusion, MultFusion, NoFusion
from pvhdet.models.lifter import FeaturePullingLifter, GroundHomographyLifter
from pvhdet.models.occupancy import NoOccupancy, ProbabilisticVisualHull, VisualHull

OCCUPANCIES = {"none": NoOccupancy, "visual_hull": VisualHull, "pvh": ProbabilisticVisualHull}
FUSIONS = {"none": NoFusion, "concat": ConcatFusion, "mult": MultFusion, "mult_add": MultAddFusion, "mult_concat": MultConcatFusion}
LIFTERS = ("feature_pulling", "ground_homography")


def _choose(kind: str, name: str, options) -> None:
    if name not in options:
        raise ValueError(f"unknown {kind} {name!r}; expected one of {', '.join(map(str, options))}")


def build_detector(
    *,
    bev: WorldGrid,
    encoder_depth: int = 18,
    pretrained: str = "none",
    feature_channels: int = 128,
    frozen_bn: bool = False,
    checkpoint_encoder: bool = False,
    lifter: str = "feature_pulling",
    z_range: tuple[float, float] = (0.0, 2.0),
    nz: int = 4,
    cache_plans: bool = True,
    occupancy: str = "pvh",
    mask_threshold: float = 0.5,
    blur_sigma: float = 1.0,
    fusion: str = "mult_concat",
    bev_channels: int = 128,
    decoder_channels: int = 128,
    decoder_pretrained: str = "none",
    image_heads: bool = True,
) -> MultiviewDetector:
    """The detector on the BEV grid ``bev`` (the data's, e.g. ``DataModule.bev_grid``).

    Defaults are the paper's model (ResNet-18 encoder and decoder, 3D feature pulling over
    ``nz`` levels of ``z_range`` metres, PVH fused by multiply-and-concatenate) without pretrained
    weights (``pretrained="imagenet"`` or a path, see :func:`~pvhdet.models.encoder.torchvision_resnet`).
    ``occupancy``: none | visual_hull | pvh; ``fusion``: none | concat | mult | mult_add | mult_concat;
    ``lifter``: feature_pulling | ground_homography (one level at z = 0)."""
    _choose("encoder depth", encoder_depth, RESNET_DEPTHS)
    _choose("lifter", lifter, LIFTERS)
    _choose("occupancy", occupancy, OCCUPANCIES)
    _choose("fusion", fusion, FUSIONS)
    hull = {} if occupancy == "none" else {"blur_sigma": blur_sigma, "mask_threshold": mask_threshold}
    return MultiviewDetector(
        encoder=ResNetEncoder(encoder_depth, pretrained, feature_channels, frozen_bn, checkpoint_encoder),
        lifter=FeaturePullingLifter(bev, z_range, nz, cache_plans) if lifter == "feature_pulling" else GroundHomographyLifter(bev, cache_plans),
        occupancy=OCCUPANCIES[occupancy](**hull),
        fusion=FUSIONS[fusion],
        decoder=partial(ResNetBEVDecoder, out_channels=decoder_channels, pretrained=decoder_pretrained),
        bev_channels=bev_channels,
        image_heads=image_heads,
    )
