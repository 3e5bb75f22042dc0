"""The ResNet encoder: shapes, depths, normalisation, channels-last and bf16, weights from files, offline errors, frozen BatchNorm."""

from __future__ import annotations

import pytest
import torch
import torchvision
from torchvision.ops.misc import FrozenBatchNorm2d

from pvhdet.models.decoder import ResNetBEVDecoder
from pvhdet.models.encoder import ENCODER_PREFIXES, ResNetEncoder, torchvision_resnet
from tests.models.blocks import assert_grad_reaches, relative_error

RESNET18_IMAGENET_FILE = "resnet18-f37072fd.pth"  # torchvision's published IMAGENET1K_V1 file name


def random_resnet_state(depth: int) -> dict[str, torch.Tensor]:
    """A torchvision ResNet state_dict with every tensor randomised (BN stats included)."""
    state = torchvision.models.get_model(f"resnet{depth}", weights=None).state_dict()
    return {k: torch.randn_like(v.float()).to(v.dtype) if v.is_floating_point() else v for k, v in state.items()}


def assert_loaded(module: torch.nn.Module, state: dict[str, torch.Tensor], prefix: str) -> None:
    own = module.state_dict()
    for key, value in own.items():
        assert torch.equal(value, state[prefix + key]), prefix + key


@pytest.mark.parametrize("shape", [(2, 64, 96), (1, 32, 48), (3, 48, 16)])
def test_encoder_output_shape(shape):
    bv, h, w = shape
    encoder = ResNetEncoder(depth=18, out_channels=32)
    out = encoder(torch.rand(bv, 3, h, w))
    assert encoder.out_channels == 32 and encoder.stride == 4
    assert out.shape == (bv, 32, h // 4, w // 4)


@pytest.mark.parametrize("depth", [18, 34, 50])
def test_encoder_depths(depth):
    encoder = ResNetEncoder(depth=depth, out_channels=16)
    images = torch.rand(2, 3, 64, 96)
    out = encoder(images)
    assert out.shape == (2, 16, 16, 24)
    out.square().mean().backward()
    assert_grad_reaches(encoder.stem[0].weight)


@pytest.mark.parametrize("shape", [(2, 3, 60, 96), (2, 3, 64, 100), (2, 4, 64, 96), (3, 64, 96)])
def test_encoder_rejects_bad_input(shape):
    with pytest.raises(ValueError, match="multiples of 16|BV x 3 x H x W"):
        ResNetEncoder(depth=18)(torch.rand(*shape))


def test_encoder_rejects_unknown_depth():
    with pytest.raises(ValueError, match="depth"):
        ResNetEncoder(depth=101)


def test_encoder_normalises_with_imagenet_statistics():
    encoder = ResNetEncoder(depth=18).eval()
    seen = []
    encoder.stem[0].register_forward_hook(lambda module, args, out: seen.append(args[0]))
    images = torch.rand(1, 3, 32, 32)
    encoder(images)
    mean = torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1)
    std = torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1)
    torch.testing.assert_close(seen[0], (images - mean) / std)


def test_encoder_channels_last_and_bf16_autocast_agree_with_fp32():
    encoder = ResNetEncoder(depth=18, out_channels=32).eval()
    images = torch.rand(2, 3, 64, 96)
    with torch.no_grad():
        reference = encoder(images)
        encoder = encoder.to(memory_format=torch.channels_last)
        images_cl = images.to(memory_format=torch.channels_last)
        torch.testing.assert_close(encoder(images_cl), reference, rtol=1e-4, atol=1e-4)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            low = encoder(images_cl)
    assert low.dtype == torch.bfloat16
    assert relative_error(low, reference) < 0.05


def test_local_weights_roundtrip(tmp_path):
    state = random_resnet_state(18)
    path = tmp_path / "r18.pth"
    torch.save(state, path)
    encoder = ResNetEncoder(depth=18, pretrained=str(path))
    assert_loaded(encoder.stem[0], state, "conv1.")
    assert_loaded(encoder.stem[1], state, "bn1.")
    for name in ("layer1", "layer2", "layer3"):
        assert_loaded(getattr(encoder, name), state, name + ".")
    decoder = ResNetBEVDecoder(in_channels=8, out_channels=8, pretrained=str(path))
    for name in ("layer1", "layer2", "layer3"):
        assert_loaded(getattr(decoder, name), state, name + ".")


def test_local_weights_errors_name_the_file(tmp_path):
    missing = tmp_path / "nowhere.pth"
    with pytest.raises(ValueError, match="nowhere.pth"):
        ResNetEncoder(depth=18, pretrained=str(missing))
    unrelated = tmp_path / "unrelated.pth"
    torch.save({"head.weight": torch.zeros(3)}, unrelated)
    with pytest.raises(RuntimeError, match="unrelated.pth"):
        ResNetEncoder(depth=18, pretrained=str(unrelated))
    with pytest.raises(RuntimeError, match="unrelated.pth"):
        ResNetBEVDecoder(in_channels=8, pretrained=str(unrelated))
    wrong_depth = tmp_path / "r50.pth"
    torch.save(torchvision.models.resnet50(weights=None).state_dict(), wrong_depth)
    with pytest.raises(RuntimeError, match="r50.pth"):
        ResNetEncoder(depth=18, pretrained=str(wrong_depth))


def test_offline_imagenet_error_names_file_and_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("PVHDET_OFFLINE", "1")
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    checkpoints = tmp_path / "hub" / "checkpoints"
    for build in (lambda: ResNetEncoder(depth=18, pretrained="imagenet"), lambda: ResNetBEVDecoder(in_channels=8, pretrained="imagenet")):
        with pytest.raises(RuntimeError) as info:
            build()
        assert RESNET18_IMAGENET_FILE in str(info.value)
        assert str(checkpoints) in str(info.value)


def test_offline_imagenet_reads_the_hub_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PVHDET_OFFLINE", "1")
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    checkpoints = tmp_path / "hub" / "checkpoints"
    checkpoints.mkdir(parents=True)
    state = random_resnet_state(18)
    torch.save(state, checkpoints / RESNET18_IMAGENET_FILE)
    encoder = ResNetEncoder(depth=18, pretrained="imagenet")
    assert_loaded(encoder.layer2, state, "layer2.")


def test_frozen_batchnorm_encoder_trunk_is_fixed():
    enc = ResNetEncoder(18, "none", 16, frozen_bn=True)
    frozen = [m for m in enc.modules() if isinstance(m, FrozenBatchNorm2d)]
    assert len(frozen) == 1 + 2 * 2 * 3 + 2  # stem + two BNs per block, 2 blocks x 3 layers + 2 downsample BNs
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in (enc.stem, enc.layer1, enc.layer2, enc.layer3) for m in m.modules())
    x = torch.rand(2, 3, 64, 64)
    enc.train()
    a = enc.layer1(enc.stem(x))
    enc.eval()
    torch.testing.assert_close(a, enc.layer1(enc.stem(x)))  # no batch statistics in the trunk


@pytest.mark.parametrize("depth", [18, 50])
def test_narrowed_resnet_is_torchvisions_at_a_fraction_of_the_width(depth):
    """Every tensor of a width-32 ResNet has torchvision's shape with each channel axis halved
    (the image's 3 input channels and the 1000 classes aside), and the whole network runs."""
    full = torchvision.models.get_model(f"resnet{depth}", weights=None).state_dict()
    narrow = torchvision_resnet(depth, "none", ENCODER_PREFIXES, width=32)
    state = narrow.state_dict()
    assert state.keys() == full.keys()

    def halved(key: str, shape: torch.Size) -> tuple[int, ...]:
        if key == "conv1.weight":
            return (shape[0] // 2, *shape[1:])
        if key == "fc.weight":
            return (shape[0], shape[1] // 2)
        if key == "fc.bias" or key.endswith("num_batches_tracked"):
            return tuple(shape)
        return tuple(n // 2 if axis < 2 else n for axis, n in enumerate(shape))

    for key, value in state.items():
        assert tuple(value.shape) == halved(key, full[key].shape), key
    assert narrow(torch.rand(1, 3, 64, 64)).shape == (1, 1000)


def test_encoder_and_decoder_width():
    encoder = ResNetEncoder(depth=18, out_channels=16, width=16)
    out = encoder(torch.rand(2, 3, 64, 96))
    assert out.shape == (2, 16, 16, 24)
    assert [layer[-1].conv2.out_channels for layer in (encoder.layer1, encoder.layer2, encoder.layer3)] == [16, 32, 64]
    out.square().mean().backward()
    assert_grad_reaches(encoder.stem[0].weight)
    decoder = ResNetBEVDecoder(in_channels=8, out_channels=8, width=16)
    assert decoder(torch.randn(1, 8, 20, 27)).shape == (1, 8, 20, 27)
    assert decoder.layer3[-1].conv2.out_channels == 64


def test_width_other_than_64_refuses_pretrained_weights(tmp_path):
    path = tmp_path / "resnet18.pth"
    torch.save(random_resnet_state(18), path)
    with pytest.raises(ValueError, match="width 64 only, got width 32"):
        ResNetEncoder(depth=18, pretrained=str(path), width=32)
    with pytest.raises(ValueError, match="positive"):
        ResNetEncoder(depth=18, width=0)
