"""The records passed between the data and the models, with their shapes: :class:`Batch` (what
the DataModule's loaders yield and the detector and its loss read) and :class:`DetectorOutputs`
(what the detector returns). Both are typed dicts, so they collate, move between devices and
export as the dicts they are at run time.

Naming: an output ``<name>`` is trained against the batch's ``target_<name>``; a head change
therefore touches the head (:mod:`pvhdet.models.heads`), its target (:mod:`pvhdet.data.targets`)
and its loss term (:mod:`pvhdet.models.losses`), and nothing else.

Shapes: B samples, V views, network input H x W, encoder stride s (feature maps h x w = H/s x
W/s), BEV grid Y x X, Z height levels, M = ``max_objects``. A dataset sample is the same record
without the leading B.
"""

from __future__ import annotations

from typing import TypedDict

from torch import Tensor


class Batch(TypedDict, total=False):
    """A collated batch. Always present: the views, the BEV targets, the ground truth and frame;
    ``silhouettes`` only when the model builds an occupancy volume; ``target_img_silhouette``
    only for a model with a silhouette head; the image targets only where the dataset draws them
    (training data, the image heads)."""

    # the views
    images: Tensor  # B x V x 3 x H x W float32 in [0, 1]
    K: Tensor  # B x V x 3 x 3 intrinsics of the network input (after augmentation)
    cam_T_world: Tensor  # B x V x 3 x 4 extrinsics, metres (of the shifted world when augmenting)
    depth_sign: Tensor  # B x V, +1 / -1 (see pvhdet.geometry.camera)
    content: Tensor  # B x V x 4 (u0, v0, u1, v1) pixel edges of each view's real image content
    silhouettes: Tensor  # B x V x 1 x H x W in [0, 1]
    # targets (of the outputs of the same name without target_)
    target_center: Tensor  # B x 1 x Y x X BEV centre Gaussians
    target_offset: Tensor  # B x M x 2 sub-cell offsets (dx, dy) in [0, 1) of the people's centre cells
    target_index: Tensor  # B x M int64 centre cell index iy * X + ix
    target_mask: Tensor  # B x M bool, True for the entries that hold a person
    target_img_center: Tensor  # B x V x 1 x h x w box-centre Gaussians
    target_img_foot: Tensor  # B x V x 1 x h x w foot (bottom-centre) Gaussians
    target_img_silhouette: Tensor  # B x V x 1 x h x w share of each feature pixel that is person (silhouette head)
    # ground truth
    world_xy: Tensor  # B x M x 2 annotated positions, metres
    world_mask: Tensor  # B x M bool
    frame: Tensor  # B int64 frame numbers


class DetectorOutputs(TypedDict, total=False):
    """What :class:`pvhdet.models.MultiviewDetector` returns: always ``center`` and ``offset``;
    ``img_center``/``img_foot`` with image heads; ``img_silhouette`` with a silhouette head;
    ``occupancy`` when a volume is built."""

    center: Tensor  # B x 1 x Y x X BEV centre logits
    offset: Tensor  # B x 2 x Y x X sub-cell offsets (dx, dy) of every cell
    img_center: Tensor  # B*V x 1 x h x w box-centre logits
    img_foot: Tensor  # B*V x 1 x h x w foot logits
    img_silhouette: Tensor  # B*V x 1 x h x w person-mask logits (silhouette head)
    occupancy: Tensor  # B x 1 x Z x Y x X occupancy volume in [0, 1]
