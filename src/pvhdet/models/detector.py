"""The multi-view detector: wires encoder -> lifter -> occupancy -> fusion -> BEV -> decoder -> heads
(and, optionally, a per-view silhouette head on the encoder's features).

It only composes parts (their roles and contracts: :mod:`pvhdet.models.parts`) and sizes each
from what the previous one declares: the fusion from the encoder's and the occupancy's channels,
the Z compressor from the fusion's channels and the lifter's levels, the decoder from the Z
compressor, the heads from the decoder and the encoder. A wrong combination (a fusion that needs
an occupancy volume without one, a part of the wrong role) is refused here with a clear error.
Batch and output keys and shapes: :mod:`pvhdet.records`.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import nn
from torch.profiler import record_function

from pvhdet.geometry import stack_projections
from pvhdet.models.bev import ZCompressor
from pvhdet.models.frame_norm import set_frame_statistics, uses_frame_statistics
from pvhdet.models.heads import DetectionHeads, SilhouetteHead
from pvhdet.models.occupancy import NoOccupancy
from pvhdet.models.parts import Decoder, Encoder, Fusion, Lifter, Occupancy
from pvhdet.models.plan import SamplingPlan
from pvhdet.records import Batch, DetectorOutputs


def _check_role(part: object, role: type, name: str) -> None:
    if not isinstance(part, role):
        raise TypeError(f"{name} must be a pvhdet.models.parts.{role.__name__} (see its contract), got {type(part).__name__}")


class MultiviewDetector(nn.Module):
    """``forward(batch: Batch) -> DetectorOutputs`` (:mod:`pvhdet.records`: ``center``,
    ``offset``, the image heads' ``img_center``/``img_foot``, the silhouette head's
    ``img_silhouette`` and the ``occupancy`` volume). ``forward(batch, image_heads=False)``
    leaves out the per-view heads (image heads, silhouette head): their maps are training
    targets, and detection needs only ``center`` and ``offset`` (at the paper's scale the image
    heads are 13 % of the forward's FLOPs).

    ``fusion`` and ``decoder`` are factories: ``fusion(feature_channels=, occupancy_channels=)``
    and ``decoder(in_channels=)`` (Hydra ``_partial_`` configs, or classes). Build it with
    :func:`pvhdet.models.build_detector` (its defaults are the packaged configs')."""

    def __init__(
        self,
        encoder: Encoder,
        lifter: Lifter,
        occupancy: Occupancy,
        fusion: Callable[..., Fusion],
        decoder: Callable[..., Decoder],
        *,
        bev_channels: int,
        image_heads: bool,
        head_channels: int,
        head_norm: str,
        silhouette_head: bool = False,
        silhouette_upsample: int = 1,
    ) -> None:
        super().__init__()
        _check_role(encoder, Encoder, "encoder")
        _check_role(lifter, Lifter, "lifter")
        _check_role(occupancy, Occupancy, "occupancy")
        fusion = fusion(feature_channels=encoder.out_channels, occupancy_channels=max(occupancy.out_channels, 1))
        _check_role(fusion, Fusion, "fusion")
        if fusion.needs_occupancy and occupancy.out_channels == 0:
            raise ValueError(f"fusion '{type(fusion).__name__}' needs an occupancy volume; choose occupancy=pvh or visual_hull")
        self.encoder = encoder
        self.lifter = lifter
        self.occupancy = occupancy if fusion.needs_occupancy else NoOccupancy()  # fusion=none ignores it
        self.fusion = fusion
        self.z_compressor = ZCompressor(fusion.out_channels, lifter.nz, bev_channels)
        self.decoder = decoder(in_channels=self.z_compressor.out_channels)
        _check_role(self.decoder, Decoder, "decoder")
        self.heads = DetectionHeads(self.decoder.out_channels, encoder.out_channels if image_heads else None, head_channels, head_norm)
        self.silhouette_head = SilhouetteHead(encoder.out_channels, head_channels, head_norm, silhouette_upsample) if silhouette_head else None
        if self.silhouette_head is not None and encoder.stride % self.silhouette_head.upsample:
            raise ValueError(f"silhouette_upsample {silhouette_upsample} must divide the encoder's stride {encoder.stride}")

    def use_frame_statistics(self, enabled: bool = True) -> None:
        """At inference, normalise the encoder's BatchNorms by each frame's own statistics (over
        its V views) instead of the running ones of training (:mod:`pvhdet.models.frame_norm`):
        for cameras whose pixels differ from the training data's. :meth:`forward` then encodes
        the frames of a batch one at a time, so that a frame's result does not depend on the
        others; :meth:`segment` normalises by the views it is given. Training is unchanged."""
        set_frame_statistics(self.encoder, enabled)

    @property
    def frame_statistics(self) -> bool:
        """Whether :meth:`use_frame_statistics` is on."""
        return uses_frame_statistics(self.encoder)

    @property
    def needs_silhouettes(self) -> bool:
        """Whether batches must carry silhouettes (an occupancy volume is built and used)."""
        return self.occupancy.needs_silhouettes

    @property
    def mask_threshold(self) -> float | None:
        """The threshold the occupancy binarises silhouettes at (None without an occupancy volume)."""
        return self.occupancy.mask_threshold if self.needs_silhouettes else None

    @property
    def has_silhouette_head(self) -> bool:
        """Whether it predicts ``img_silhouette`` (so the data must serve ``target_img_silhouette``)."""
        return self.silhouette_head is not None

    def segment(self, images: torch.Tensor, size: tuple[int, int] | None = None) -> torch.Tensor:
        """Person probabilities of views ``images`` N x 3 x H x W in [0, 1] -> N x 1 x H x W (or at
        ``size``, the logits upsampled to it) from the encoder and the silhouette head alone
        (ValueError without the head). With :meth:`use_frame_statistics`, the N views are
        normalised together: give it one frame's views."""
        if self.silhouette_head is None:
            raise ValueError("this detector has no silhouette head (build it with silhouette_head=True)")
        return self.silhouette_head.probabilities(self.silhouette_head(self.encoder(images)), size or tuple(images.shape[-2:]))

    @property
    def image_stride(self) -> int:
        """Stride of the image heads' maps (the encoder's): their targets are drawn at it."""
        return self.encoder.stride

    @property
    def silhouette_stride(self) -> int:
        """Input pixels per cell of the silhouette head's map (its targets are drawn at it): the
        encoder's stride divided by the head's upsampling (the encoder's without a head)."""
        return self.encoder.stride // (self.silhouette_head.upsample if self.silhouette_head is not None else 1)

    def forward(self, batch: Batch, image_heads: bool = True) -> DetectorOutputs:
        images = batch["images"]  # B x V x 3 x H x W
        if self.needs_silhouettes and "silhouettes" not in batch:
            raise ValueError("occupancy needs silhouettes but the batch has none; set data.silhouettes=<source>")
        # record_function: the stages as torch.profiler shows them (no cost when it is off)
        with record_function("encoder"):
            if self.frame_statistics and not self.training:  # each frame normalised by its own views
                feat = torch.cat([self.encoder(views) for views in images])  # B*V x C x h x w
            else:
                feat = self.encoder(images.flatten(0, 1))  # B*V x C x h x w
        with record_function("plan"):
            plan = self.plan(batch, tuple(feat.shape[-2:]))
        return self.forward_planned(feat, batch.get("silhouettes"), plan, image_heads)

    def plan(self, batch: Batch, feat_size: tuple[int, int]) -> SamplingPlan:
        """The lifter's sampling plan of the batch's cameras for features of ``feat_size``."""
        pix_T_world = stack_projections(batch["K"], batch["cam_T_world"])  # B x V x 3 x 4
        return self.lifter.plan(pix_T_world, batch["depth_sign"], tuple(batch["images"].shape[-2:]), feat_size, batch.get("content"))

    def forward_planned(self, feat: torch.Tensor, silhouettes: torch.Tensor | None, plan: SamplingPlan, image_heads: bool = True) -> DetectorOutputs:
        """Everything after the encoder: ``feat`` B*V x C x h x w, ``silhouettes`` B x V x 1 x H x W
        (or None without an occupancy volume) and the batch's plan -> the outputs of :meth:`forward`
        (without the per-view heads' unless ``image_heads``)."""
        with record_function("lift"):
            volume = self.lifter(feat, plan)  # B x C x Z x Y x X
        with record_function("occupancy"):
            occupancy = self.occupancy(silhouettes, plan)  # B x 1 x Z x Y x X | None
        with record_function("fusion_bev"):
            bev = self.z_compressor(self.fusion(volume, occupancy))  # B x Cb x Y x X
        with record_function("decoder"):
            decoded = self.decoder(bev)
        with record_function("heads"):
            out = self.heads.forward_bev(decoded)
            if image_heads and self.heads.has_image_heads:
                out.update(self.heads.forward_image(feat))
            if image_heads and self.silhouette_head is not None:
                out["img_silhouette"] = self.silhouette_head(feat)  # B*V x 1 x kh x kw (k: its upsampling)
        if occupancy is not None:
            out["occupancy"] = occupancy
        return out
