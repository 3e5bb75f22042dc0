"""BEV decoder: ResNet-18 layers 1-3 on the BEV map and an upsampling path fused by deformable convs.

Downsampling (the paper: "downsampled by a factor of 2 in each layer of the ResNet"): a 3x3
stride-2 stem conv maps the input to ``width`` (64) channels at 1/2 size, so layer1 runs at 1/2, layer2 at
1/4 and layer3 at 1/8 of the input (as in TrackTacular's decoder). Upsampling path: each deeper
map is resized bilinearly to the next larger map's exact size (odd sizes included), concatenated
with it and fused by :class:`DeformFusion`; the last fusion uses the input BEV map itself as the
skip, so the output has exactly the input's Y x X.
"""

from __future__ import annotations

import torch
from torch import Tensor, nn
from torchvision.ops import DeformConv2d

from pvhdet.models.deform import deform_conv3x3
from pvhdet.models.encoder import RESNET_WIDTH, layer_width, torchvision_resnet, upsample_concat
from pvhdet.models.parts import Decoder

DECODER_PREFIXES = ("layer1.", "layer2.", "layer3.")
MIN_BEV_SIZE = 8  # the 1/8 level must keep at least one cell


class DeformFusion(nn.Module):
    """3x3 deformable conv + BatchNorm + ReLU, offsets predicted from the input by a plain 3x3 conv.

    The offset conv starts at zero, so at initialisation the block is a plain 3x3 conv + BN + ReLU.
    The weights live in a ``torchvision.ops.DeformConv2d``; the kernel is chosen per device by
    :func:`~pvhdet.models.deform.deform_conv3x3`. On CUDA it runs in float32 outside autocast
    (torchvision's kernel has no bf16); the CPU form runs in the autocast dtype.
    """

    def __init__(self, in_channels: int, out_channels: int) -> None:
        super().__init__()
        self.offset = nn.Conv2d(in_channels, 2 * 3 * 3, 3, padding=1)
        nn.init.zeros_(self.offset.weight)
        nn.init.zeros_(self.offset.bias)
        self.deform = DeformConv2d(in_channels, out_channels, 3, padding=1, bias=False)
        self.bn = nn.BatchNorm2d(out_channels)
        self.relu = nn.ReLU(inplace=True)

    def forward(self, x: Tensor) -> Tensor:
        offset = self.offset(x)  # B x 18 x H x W, (dy, dx) per kernel tap
        if x.is_cuda:
            with torch.autocast(device_type="cuda", enabled=False):
                y = deform_conv3x3(x.float(), offset.float(), self.deform.weight)  # B x out x H x W
        else:
            y = deform_conv3x3(x, offset.to(x.dtype), self.deform.weight.to(x.dtype))
        return self.relu(self.bn(y))


class ResNetBEVDecoder(Decoder):
    """BEV features B x in_channels x Y x X -> B x out_channels x Y x X, for any Y, X >= 8.

    ``pretrained`` ("none", "imagenet" or a path, see :func:`torchvision_resnet`) initialises
    ResNet-18 layer1-3 only; the stem conv and the fusion blocks are always new. ``frozen_bn``:
    the BatchNorms of layer1-3 are frozen at their loaded values (TrackTacular freezes its
    decoder trunk's); the stem's and the fusion blocks' still train. ``width``: layer1's
    channels (torchvision's 64; see :func:`torchvision_resnet`).
    """

    def __init__(
        self, in_channels: int, out_channels: int = 128, pretrained: str = "none", frozen_bn: bool = False, width: int = RESNET_WIDTH
    ) -> None:
        super().__init__()
        resnet = torchvision_resnet(18, pretrained, DECODER_PREFIXES, frozen_bn, width)
        self.in_channels, self.out_channels = in_channels, out_channels
        c1, c2, c3 = (layer_width(layer) for layer in (resnet.layer1, resnet.layer2, resnet.layer3))  # width x 1, 2, 4
        self.stem = nn.Sequential(
            nn.Conv2d(in_channels, c1, 3, stride=2, padding=1, bias=False),
            nn.BatchNorm2d(c1),
            nn.ReLU(inplace=True),
        )
        self.layer1, self.layer2, self.layer3 = resnet.layer1, resnet.layer2, resnet.layer3
        self.fuse2 = DeformFusion(c3 + c2, c2)
        self.fuse1 = DeformFusion(c2 + c1, c1)
        self.fuse0 = DeformFusion(c1 + in_channels, out_channels)

    def forward(self, bev: Tensor) -> Tensor:
        if bev.ndim != 4 or bev.shape[1] != self.in_channels:
            raise ValueError(f"bev must be B x {self.in_channels} x Y x X, got shape {tuple(bev.shape)}")
        if min(bev.shape[-2:]) < MIN_BEV_SIZE:
            raise ValueError(f"BEV size must be at least {MIN_BEV_SIZE} x {MIN_BEV_SIZE}, got {tuple(bev.shape[-2:])}")
        x1 = self.layer1(self.stem(bev))  # B x c1 x Y/2 x X/2 (c1 = width)
        x2 = self.layer2(x1)  # B x 2 c1 x Y/4 x X/4
        x3 = self.layer3(x2)  # B x 4 c1 x Y/8 x X/8
        x = self.fuse2(upsample_concat(x3, x2))  # B x 2 c1 x Y/4 x X/4
        x = self.fuse1(upsample_concat(x, x1))  # B x c1 x Y/2 x X/2
        return self.fuse0(upsample_concat(x, bev))  # B x out_channels x Y x X
