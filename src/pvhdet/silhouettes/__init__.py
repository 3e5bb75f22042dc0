"""Silhouette producers: Mask R-CNN, background subtraction and filled boxes, written to the mask
store of :mod:`pvhdet.data.masks` by the resumable driver :func:`compute_silhouettes`.

Sources: ``maskrcnn`` (the paper's), ``background`` (online background subtraction, no weights)
and ``boxes`` (filled annotation boxes, an oracle); ``rendered`` masks come from the simulator.
The datasets read the masks (and degrade them at load time, :mod:`pvhdet.data.mask_errors`)
without importing this package.
"""

from pvhdet.silhouettes.compute import PRODUCERS, compute_silhouettes

__all__ = ["PRODUCERS", "compute_silhouettes"]
