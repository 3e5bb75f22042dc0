"""The one way to build a detector: :func:`build_detector`, from the configs of its parts.

A part is given as the name of a packaged config option (``occupancy="pvh_min2"``: the file
``conf/occupancy/pvh_min2.yaml`` with its ``defaults:``), as a dict of overrides of the default
option (``encoder={"out_channels": 64}``), or as a whole config with its ``_target_`` (what Hydra
composes, and what a checkpoint stores). Every option the Hydra groups offer is therefore reachable
from Python and the other way round, and the defaults are stated once, in those YAML files (the
detector's own, ``bev_channels``, ``image_heads``, ``silhouette_head``, ``silhouette_upsample`` and the heads'
``head_channels``/``head_norm``, in ``conf/model/default.yaml``; the default
option of each group in ``conf/config.yaml``). The
LightningModule builds its detector through this function too.

    from pvhdet.models import build_detector
    net = build_detector(grid=voxel_grid(dm.bev_grid, nz=4), occupancy="pvh_min2", encoder={"out_channels": 64})
"""

from __future__ import annotations

from importlib import resources
from typing import Any

import hydra
import yaml

from pvhdet.geometry import VoxelGrid, WorldGrid
from pvhdet.models.detector import MultiviewDetector

PARTS = ("encoder", "lifter", "occupancy", "fusion", "decoder")  # the config groups of the parts
DETECTOR_OPTIONS = (
    "bev_channels",
    "image_heads",
    "head_channels",
    "head_norm",
    "silhouette_head",
    "silhouette_upsample",
)  # the detector's own options, in conf/model/default.yaml

PartSpec = str | dict[str, Any] | None


def _conf_file(*path: str) -> dict:
    return yaml.safe_load(resources.files("pvhdet.conf").joinpath(*path).read_text()) or {}


def packaged_options(group: str) -> list[str]:
    """The option names of a packaged part group (the YAML files of ``conf/<group>/``)."""
    return sorted(p.name.removesuffix(".yaml") for p in resources.files("pvhdet.conf").joinpath(group).iterdir() if p.name.endswith(".yaml"))


def option_config(group: str, name: str) -> dict:
    """The packaged option ``conf/<group>/<name>.yaml`` with its ``defaults:`` merged as Hydra
    merges these flat part configs: each listed option in order, the file itself at ``_self_``
    (at the end where the list does not name it)."""
    if name not in packaged_options(group):
        raise ValueError(f"unknown {group} {name!r}; expected one of {', '.join(packaged_options(group))}")
    raw = _conf_file(group, f"{name}.yaml")
    entries = raw.pop("defaults", [])
    merged: dict = {}
    for entry in entries if "_self_" in entries else [*entries, "_self_"]:
        merged.update(raw if entry == "_self_" else option_config(group, entry))
    return merged


def default_options() -> dict[str, str]:
    """The option of every part group that ``conf/config.yaml``'s defaults list chooses."""
    chosen = {k: v for entry in _conf_file("config.yaml")["defaults"] if isinstance(entry, dict) for k, v in entry.items()}
    return {group: chosen[group] for group in PARTS}


def part_config(group: str, spec: PartSpec) -> dict:
    """A part's whole config from its spec: an option name, overrides of the default option, or a
    config with ``_target_`` (returned as it is); None is the default option."""
    if spec is None:
        return option_config(group, default_options()[group])
    if isinstance(spec, str):
        return option_config(group, spec)
    if "_target_" in spec:
        return dict(spec)
    return {**option_config(group, default_options()[group]), **spec}


def detector_defaults() -> dict:
    """The detector's own options (:data:`DETECTOR_OPTIONS`) as ``conf/model/default.yaml`` states them."""
    model = _conf_file("model", "default.yaml")
    return {k: model[k] for k in DETECTOR_OPTIONS}


def voxel_grid(bev: WorldGrid, z_range: tuple[float, float] | None = None, nz: int | None = None) -> VoxelGrid:
    """The voxel grid over ``bev`` with ``z_range``/``nz`` or, where not given, ``conf/grid/default.yaml``'s."""
    grid = _conf_file("grid", "default.yaml")
    return VoxelGrid(bev, tuple(grid["z_range"]) if z_range is None else z_range, grid["nz"] if nz is None else nz)


def build_detector(
    *,
    grid: VoxelGrid,
    encoder: PartSpec = None,
    lifter: PartSpec = None,
    occupancy: PartSpec = None,
    fusion: PartSpec = None,
    decoder: PartSpec = None,
    bev_channels: int | None = None,
    image_heads: bool | None = None,
    head_channels: int | None = None,
    head_norm: str | None = None,
    silhouette_head: bool | None = None,
    silhouette_upsample: int | None = None,
) -> MultiviewDetector:
    """The detector on the voxel grid ``grid`` (over the data's BEV grid, e.g.
    ``voxel_grid(dm.bev_grid, nz=2)``), its parts
    from their specs (see the module docstring); the defaults are the paper's model without
    pretrained weights. The fusion and decoder configs are ``_partial_``: the detector sizes them
    from the channels the other parts declare; the lifter gets ``grid``."""
    if not isinstance(grid, VoxelGrid):
        raise TypeError(f"grid must be a pvhdet.geometry.VoxelGrid (voxel_grid(bev) builds one over a BEV grid), got {type(grid).__name__}")
    specs = {"encoder": encoder, "lifter": lifter, "occupancy": occupancy, "fusion": fusion, "decoder": decoder}
    configs = {group: part_config(group, spec) for group, spec in specs.items()}
    given = {
        "bev_channels": bev_channels,
        "image_heads": image_heads,
        "head_channels": head_channels,
        "head_norm": head_norm,
        "silhouette_head": silhouette_head,
        "silhouette_upsample": silhouette_upsample,
    }
    options = {k: detector_defaults()[k] if v is None else v for k, v in given.items()}
    return MultiviewDetector(
        encoder=hydra.utils.instantiate(configs["encoder"]),
        lifter=hydra.utils.instantiate(configs["lifter"], _partial_=True)(grid=grid),  # grid stays a VoxelGrid
        occupancy=hydra.utils.instantiate(configs["occupancy"]),
        fusion=hydra.utils.instantiate(configs["fusion"]),
        decoder=hydra.utils.instantiate(configs["decoder"]),
        **options,
    )
