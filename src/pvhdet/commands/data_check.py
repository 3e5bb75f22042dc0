"""``pvhdet data-check``: print the dataset report; structural problems exit non-zero. With
``source=<silhouette source>``, also the quality of those silhouettes (:mod:`pvhdet.silhouettes.quality`):
IoU against ``mask_reference`` (where its masks exist) and the annotated boxes they cover."""

from __future__ import annotations

from omegaconf import DictConfig

from pvhdet.data.check import check_dataset
from pvhdet.data.folders import one_folder
from pvhdet.data.formats import resolve_layout
from pvhdet.silhouettes.quality import quality_table


def main(cfg: DictConfig) -> dict:
    root = one_folder(cfg.data.root)
    report = check_dataset(root, resolve_layout(root, cfg.data.format), num_views=cfg.data.get("num_views"))
    print(report.table())
    result = {c.name: c.median_px for c in report.cameras}
    if cfg.get("source"):
        table, quality = quality_table(report.index, cfg.source, cfg.get("mask_reference"), cfg.min_cover)
        print(table)
        result["masks"] = quality
    return result
