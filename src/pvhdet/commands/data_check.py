"""``pvhdet data-check``: print the dataset report; structural problems exit non-zero."""

from __future__ import annotations

from omegaconf import DictConfig

from pvhdet.data.check import check_dataset
from pvhdet.data.folders import one_folder
from pvhdet.data.formats import resolve_layout


def main(cfg: DictConfig) -> dict:
    root = one_folder(cfg.data.root)
    report = check_dataset(root, resolve_layout(root, cfg.data.format), num_views=cfg.data.get("num_views"))
    print(report.table())
    return {c.name: c.median_px for c in report.cameras}
