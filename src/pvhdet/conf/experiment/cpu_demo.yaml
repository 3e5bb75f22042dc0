# @package _global_
# `pvhdet demo`'s configuration: the CPU configuration (cpu_synthetic) at half width: the
# encoder's ResNet-18 layers 1-3 at 32 / 64 / 128 channels (torchvision's 64 / 128 / 256), the
# BEV decoder's the same, the CenterNet heads' hidden convs at 32, and 32 BEV channels out of the
# Z compressor (cpu_synthetic: 64). A PVH training step costs 41 GFLOP against 113 at full width
# (measured on one core of a 2-core AMD EPYC, AVX2, fp32: 0.96-1.03 s against 1.13-1.14 s with 64
# BEV channels, one after the other; 2.88 s at full width), so the demo takes 11.5 min on such a
# CPU (fresh clone, rendering included), at the full-width demo's MODA within seed noise (README).
# The sweeps and recipes that inherit cpu_synthetic keep its full-width trunks.
defaults:
  - cpu_synthetic

encoder: {width: 32}
decoder: {width: 32}
model: {head_channels: 32, bev_channels: 32}
