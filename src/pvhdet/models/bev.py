"""Vertical compression of the voxel feature volume into a BEV feature map."""

from __future__ import annotations

from torch import Tensor, nn


class ZCompressor(nn.Module):
    """Voxel features B x C x Z x Y x X -> BEV features B x out_channels x Y x X.

    Z is folded into channels (channel index ``c * Z + z``), then conv3x3 + BatchNorm + ReLU.
    """

    def __init__(self, in_channels: int, nz: int, out_channels: int) -> None:
        super().__init__()
        self.in_channels, self.nz, self.out_channels = in_channels, nz, out_channels
        self.conv = nn.Sequential(
            nn.Conv2d(in_channels * nz, out_channels, 3, padding=1, bias=False),
            nn.BatchNorm2d(out_channels),
            nn.ReLU(inplace=True),
        )

    def forward(self, volume: Tensor) -> Tensor:
        if volume.ndim != 5 or volume.shape[1:3] != (self.in_channels, self.nz):
            raise ValueError(f"volume must be B x {self.in_channels} x {self.nz} x Y x X (B x C x Z x Y x X), got shape {tuple(volume.shape)}")
        b, c, z, y, x = volume.shape
        if volume.requires_grad:  # the model's volume needs grad only where autograd records its forward: training
            # training: contiguous B x C*Z x Y x X (a view); oneDNN's backward of this wide conv is
            # 1.4x faster from it than from channels-last (fp32, AVX2 EPYC: 195 against 268 ms)
            folded = volume.reshape(b, c * z, y, x)
        else:
            # inference: one copy into channels-last memory (B x Y x X x C*Z), viewed as B x C*Z x Y x X,
            # whose forward is the faster one (fp32: 67 against 85 ms; bf16: 2x)
            folded = volume.permute(0, 3, 4, 1, 2).reshape(b, y, x, c * z).permute(0, 3, 1, 2)
        return self.conv(folded)  # B x out_channels x Y x X
