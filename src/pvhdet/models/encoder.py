"""Per-view image encoder: ResNet layers 1-3 with upsample-and-concatenate fusion (EarlyBird style).

Also home of :func:`torchvision_resnet`, which builds a torchvision ResNet and fills it from the
``pretrained`` setting shared by the encoder and the BEV decoder:

- ``"none"``: random initialisation;
- ``"imagenet"``: torchvision's ``IMAGENET1K_V1`` weights, read from the torch hub cache
  (``$TORCH_HOME/hub/checkpoints/<file>``) or downloaded there. With ``PVHDET_OFFLINE=1`` no
  download is attempted. A missing file raises a RuntimeError that names the file and the folder;
- any other string: path to a local ``.pth`` state_dict of the torchvision ResNet.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from urllib.parse import urlparse

import torch
import torch.nn.functional as F
import torchvision
from torch import Tensor, nn
from torch.utils.checkpoint import checkpoint as activation_checkpoint
from torchvision.ops.misc import FrozenBatchNorm2d

from pvhdet.models.parts import Encoder

RESNET_DEPTHS = (18, 34, 50)
RESNET_WIDTH = 64  # torchvision's layer1 width, the only one its (and ImageNet's) weights exist for
ENCODER_PREFIXES = ("conv1.", "bn1.", "layer1.", "layer2.", "layer3.")
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def imagenet_checkpoint(depth: int) -> tuple[str, Path]:
    """URL of torchvision's IMAGENET1K_V1 ResNet-``depth`` weights and their torch hub cache path."""
    url = torchvision.models.get_model_weights(f"resnet{depth}").IMAGENET1K_V1.url
    return url, Path(torch.hub.get_dir()) / "checkpoints" / os.path.basename(urlparse(url).path)


def _imagenet_state_dict(depth: int) -> dict[str, Tensor]:
    """ImageNet state_dict from the hub cache, downloading it unless ``PVHDET_OFFLINE=1``."""
    url, cached = imagenet_checkpoint(depth)
    remedy = f"put {cached.name} (from {url}) into {cached.parent}, or pass pretrained=<path to a local resnet{depth} .pth state_dict>"
    if os.environ.get("PVHDET_OFFLINE") == "1" and not cached.exists():
        raise RuntimeError(f"ImageNet weights for resnet{depth} are not cached and PVHDET_OFFLINE=1: {remedy}")
    try:
        return torch.hub.load_state_dict_from_url(url, progress=False, check_hash=True, weights_only=True)
    except OSError as err:  # URLError, timeouts, DNS failures
        raise RuntimeError(f"could not download ImageNet weights for resnet{depth} ({err}): {remedy}") from err


def _local_state_dict(path: str) -> dict[str, Tensor]:
    """State_dict saved at ``path`` (``torch.save(model.state_dict(), path)``)."""
    if not Path(path).is_file():
        raise ValueError(f"pretrained must be 'none', 'imagenet' or a path to a .pth state_dict; no file at {path!r}")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # unpickling errors come in many types
        raise RuntimeError(f"could not read a state_dict from {path}: {err}") from err
    if not isinstance(state, dict):
        raise RuntimeError(f"{path} holds a {type(state).__name__}, expected a state_dict (dict of tensors)")
    return state


def torchvision_resnet(
    depth: int, pretrained: str, used_prefixes: Sequence[str], frozen_bn: bool = False, width: int = RESNET_WIDTH
) -> torchvision.models.ResNet:
    """A torchvision ResNet-``depth`` initialised per ``pretrained`` (see the module docstring).
    ``frozen_bn``: its BatchNorms are ``FrozenBatchNorm2d`` (statistics and affine fixed at the
    loaded values), as detection backbones trained with small batches use. ``width``: layer1's
    channels (torchvision's 64), doubled per layer as in torchvision (:func:`narrowed`); a width
    other than 64 has no pretrained weights, so it needs ``pretrained="none"``.

    Loading is non-strict, but at least one key starting with one of ``used_prefixes`` (the parts
    the caller keeps) must be matched, otherwise the weights are rejected. Shape mismatches
    (e.g. ResNet-50 weights for depth 18) raise too. Errors name the source of the weights.
    """
    if depth not in RESNET_DEPTHS:
        raise ValueError(f"ResNet depth must be one of {RESNET_DEPTHS}, got {depth}")
    if width < 1:
        raise ValueError(f"ResNet width must be a positive number of channels, got {width}")
    if width != RESNET_WIDTH and pretrained != "none":
        raise ValueError(f"pretrained ResNet weights exist for width {RESNET_WIDTH} only, got width {width} with pretrained={pretrained!r}")
    norm = {"norm_layer": FrozenBatchNorm2d} if frozen_bn else {}
    model = torchvision.models.get_model(f"resnet{depth}", weights=None, **norm)
    if width != RESNET_WIDTH:
        return narrowed(model, width)
    if pretrained == "none":
        return model
    source = "ImageNet weights" if pretrained == "imagenet" else pretrained
    state = _imagenet_state_dict(depth) if pretrained == "imagenet" else _local_state_dict(pretrained)
    known = model.state_dict().keys()
    if not any(key in known and key.startswith(tuple(used_prefixes)) for key in state):
        raise RuntimeError(
            f"none of the keys in {source} match torchvision resnet{depth} parameters under "
            f"{tuple(used_prefixes)} (expected names like 'layer1.0.conv1.weight')"
        )
    try:
        model.load_state_dict(state, strict=False)
    except RuntimeError as err:
        raise RuntimeError(f"weights in {source} do not fit torchvision resnet{depth}: {err}") from err
    return model


def narrowed(model: torchvision.models.ResNet, width: int) -> torchvision.models.ResNet:
    """``model`` (a randomly initialised torchvision ResNet) rebuilt with ``width`` channels in its
    stem and layer1, doubling per layer (``width`` x 1, 2, 4, 8, times the block's expansion), the
    same blocks, norm layer and initialisation (torchvision's: Kaiming-normal convs, unit norms).
    A narrower trunk for a CPU: convolution cost scales with width squared."""
    block, norm = type(model.layer1[0]), type(model.bn1)
    counts = [len(layer) for layer in (model.layer1, model.layer2, model.layer3, model.layer4)]
    model.inplanes = width  # read by torchvision's _make_layer as the next block's input channels
    model.conv1 = nn.Conv2d(3, width, kernel_size=7, stride=2, padding=3, bias=False)
    model.bn1 = norm(width)
    for i, count in enumerate(counts):
        setattr(model, f"layer{i + 1}", model._make_layer(block, width * 2**i, count, stride=1 if i == 0 else 2))
    model.fc = nn.Linear(width * 8 * block.expansion, model.fc.out_features)
    for module in model.modules():
        if isinstance(module, nn.Conv2d):
            nn.init.kaiming_normal_(module.weight, mode="fan_out", nonlinearity="relu")
    return model


def layer_width(layer: nn.Sequential) -> int:
    """Output channels of a torchvision ResNet layer (BasicBlock or Bottleneck)."""
    last = layer[-1]
    return (last.conv3 if hasattr(last, "conv3") else last.conv2).out_channels


def conv_bn_relu(in_channels: int, out_channels: int) -> nn.Sequential:
    """3x3 conv (stride 1, same size) + BatchNorm + ReLU."""
    return nn.Sequential(
        nn.Conv2d(in_channels, out_channels, 3, padding=1, bias=False),
        nn.BatchNorm2d(out_channels),
        nn.ReLU(inplace=True),
    )


def upsample_concat(deep: Tensor, shallow: Tensor) -> Tensor:
    """Bilinearly resize ``deep`` to ``shallow``'s exact spatial size and concatenate on channels."""
    deep = F.interpolate(deep, size=shallow.shape[-2:], mode="bilinear", align_corners=False)
    return torch.cat([deep, shallow], dim=1)


class ResNetEncoder(Encoder):
    """Images BV x 3 x H x W in [0, 1] -> features BV x out_channels x H/4 x W/4 (channels-last memory).

    ResNet stem + layer1 (stride 4), layer2 (8), layer3 (16); layer3 is upsampled to layer2's
    size, concatenated, conv3x3+BN+ReLU; that is upsampled to layer1's size, concatenated,
    conv3x3+BN+ReLU to ``out_channels``, then a linear 1x1 conv (features may be signed).
    ImageNet normalisation happens inside ``forward``. H and W must be multiples of 16.
    ``frozen_bn``: the ResNet trunk's BatchNorms are frozen at their (ImageNet) values, as in
    TrackTacular's encoder; the fusion convs' BatchNorms still train. ``checkpoint``: in training,
    the trunk's layers keep no activations for the backward pass and are recomputed there
    (activation checkpointing: less memory at full resolution, one more trunk forward per step;
    trainable BatchNorms would see each batch twice, so use it with ``frozen_bn``). ``width``:
    layer1's channels (c1; c2 = 2 c1, c3 = 4 c1 for BasicBlocks), see :func:`torchvision_resnet`.
    """

    stride: int = 4

    def __init__(
        self,
        depth: int = 18,
        pretrained: str = "none",
        out_channels: int = 128,
        frozen_bn: bool = False,
        checkpoint: bool = False,
        width: int = RESNET_WIDTH,
    ) -> None:
        super().__init__()
        self.checkpoint = checkpoint
        resnet = torchvision_resnet(depth, pretrained, ENCODER_PREFIXES, frozen_bn, width)
        self.out_channels = out_channels
        self.stem = nn.Sequential(resnet.conv1, resnet.bn1, resnet.relu, resnet.maxpool)
        self.layer1, self.layer2, self.layer3 = resnet.layer1, resnet.layer2, resnet.layer3
        c1, c2, c3 = (layer_width(layer) for layer in (self.layer1, self.layer2, self.layer3))
        self.fuse2 = conv_bn_relu(c3 + c2, c2)
        self.fuse1 = conv_bn_relu(c2 + c1, out_channels)
        self.out = nn.Conv2d(out_channels, out_channels, 1)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)

    def _run(self, layer: nn.Module, x: Tensor) -> Tensor:
        if self.checkpoint and self.training and torch.is_grad_enabled():
            return activation_checkpoint(layer, x, use_reentrant=False)
        return layer(x)

    def forward(self, images: Tensor) -> Tensor:
        if images.ndim != 4 or images.shape[1] != 3:
            raise ValueError(f"images must be BV x 3 x H x W, got shape {tuple(images.shape)}")
        h, w = images.shape[-2:]
        if h % 16 or w % 16:
            raise ValueError(f"image height and width must be multiples of 16, got {h} x {w}")
        # channels-last from here on: the convolutions keep it (2x faster under bf16 on CPU), and the
        # lifter reads the features as a (pixel x channel) table without a copy
        x = ((images - self.mean) / self.std).contiguous(memory_format=torch.channels_last)  # BV x 3 x H x W
        x1 = self._run(self.layer1, self._run(self.stem, x))  # BV x c1 x H/4 x W/4
        x2 = self._run(self.layer2, x1)  # BV x c2 x H/8 x W/8
        x3 = self._run(self.layer3, x2)  # BV x c3 x H/16 x W/16
        x = self.fuse2(upsample_concat(x3, x2))  # BV x c2 x H/8 x W/8
        x = self.fuse1(upsample_concat(x, x1))  # BV x C x H/4 x W/4
        return self.out(x)
