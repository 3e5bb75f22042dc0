"""Per-view pedestrian silhouettes for the probabilistic visual hull.

Sources: ``maskrcnn`` (the paper's), ``background`` (OpenCV subtraction, no weights), ``boxes``
(filled annotation boxes, an oracle) and ``rendered`` (ground truth of synthetic datasets).
Precompute with :func:`compute_silhouettes`, read with :func:`silhouette_path` + :func:`read_mask`,
and degrade at load time with :class:`MaskErrorModel`. The Mask R-CNN module (torchvision) is
imported only when that source runs.
"""

from pvhdet.silhouettes.boxes import fill_boxes, scale_boxes
from pvhdet.silhouettes.degrade import MaskErrorModel
from pvhdet.silhouettes.store import (
    SOURCES,
    compute_silhouettes,
    mask_size,
    read_mask,
    silhouette_path,
    write_manifest,
    write_mask_atomic,
)

__all__ = [
    "SOURCES",
    "MaskErrorModel",
    "compute_silhouettes",
    "fill_boxes",
    "mask_size",
    "read_mask",
    "scale_boxes",
    "silhouette_path",
    "write_manifest",
    "write_mask_atomic",
]
