"""``pvhdet silhouettes source=<maskrcnn|background|boxes|learned> data=<...> data.root=<dir>``."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf

from pvhdet.data.folders import one_folder
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.silhouettes.compute import compute_silhouettes


def main(cfg: DictConfig) -> int:
    root = one_folder(cfg.data.root)
    index = load_index(root, resolve_layout(root, cfg.data.format), num_views=cfg.data.get("num_views"))
    options = OmegaConf.to_container(cfg.options, resolve=True) if cfg.get("options") else {}
    options = {k: v for k, v in options.items() if v is not None}  # null: the source's default
    written = compute_silhouettes(index, cfg.source, batch_size=cfg.batch_size, progress=True, **options)
    print(f"{written} '{cfg.source}' masks written under {index.root / 'silhouettes' / cfg.source}")
    return written
