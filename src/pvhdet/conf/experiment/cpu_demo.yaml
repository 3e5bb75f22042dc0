# @package _global_
# `pvhdet demo`'s configuration: the CPU configuration (cpu_synthetic) at half the trunk width:
# the encoder's ResNet-18 layers 1-3 at 32 / 64 / 128 channels (torchvision's 64 / 128 / 256),
# the BEV decoder's the same, the CenterNet heads' hidden convs at 32. A PVH training step costs
# half as much (52 against 113 GFLOP; 1.15 against 2.88 s measured one after the other on one core
# of a 2-core AMD EPYC, AVX2, fp32), so the demo takes 14-15 min on such a CPU, at the full-width demo's MODA (README). The
# sweeps and recipes that inherit cpu_synthetic keep its full-width trunks.
defaults:
  - cpu_synthetic

encoder: {width: 32}
decoder: {width: 32}
model: {head_channels: 32}
