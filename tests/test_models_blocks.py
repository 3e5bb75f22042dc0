"""Tests of the network building blocks: encoder, Z compression, BEV decoder, heads, losses."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
import torch.nn.functional as F
import torchvision
from torchvision.ops.misc import FrozenBatchNorm2d

from pvhdet.models.bev import ZCompressor
from pvhdet.models.decoder import DeformFusion, ResNetBEVDecoder
from pvhdet.models.encoder import ResNetEncoder
from pvhdet.models.heads import CenterNetHead, DetectionHeads
from pvhdet.models.losses import DetectionLoss, focal_loss, offset_l1

RESNET18_IMAGENET_FILE = "resnet18-f37072fd.pth"  # torchvision's published IMAGENET1K_V1 file name


@pytest.fixture(autouse=True)
def _seed():
    torch.manual_seed(0)


def relative_error(a: torch.Tensor, b: torch.Tensor) -> float:
    return ((a.float() - b.float()).norm() / b.float().norm()).item()


def assert_grad_reaches(param: torch.nn.Parameter) -> None:
    assert param.grad is not None
    assert torch.isfinite(param.grad).all()
    assert param.grad.abs().sum() > 0


def random_resnet_state(depth: int) -> dict[str, torch.Tensor]:
    """A torchvision ResNet state_dict with every tensor randomised (BN stats included)."""
    state = torchvision.models.get_model(f"resnet{depth}", weights=None).state_dict()
    return {k: torch.randn_like(v.float()).to(v.dtype) if v.is_floating_point() else v for k, v in state.items()}


def assert_loaded(module: torch.nn.Module, state: dict[str, torch.Tensor], prefix: str) -> None:
    own = module.state_dict()
    for key, value in own.items():
        assert torch.equal(value, state[prefix + key]), prefix + key


# ----------------------------------------------------------------------------------------- encoder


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


# ------------------------------------------------------------------------------------ weights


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
    for build in (lambda: ResNetEncoder(depth=18, pretrained="imagenet"),
                  lambda: ResNetBEVDecoder(in_channels=8, pretrained="imagenet")):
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


# ---------------------------------------------------------------------------------------- bev


@pytest.mark.parametrize("size", [(45, 30), (8, 9), (17, 64)])
def test_zcompressor_shape_and_gradient(size):
    compressor = ZCompressor(in_channels=6, nz=4, out_channels=10)
    volume = torch.randn(2, 6, 4, *size)
    out = compressor(volume)
    assert compressor.out_channels == 10
    assert out.shape == (2, 10, *size)
    out.square().mean().backward()
    assert_grad_reaches(compressor.conv[0].weight)


def test_zcompressor_folds_z_into_channels_as_c_times_z_plus_z():
    c, nz = 3, 4
    compressor = ZCompressor(in_channels=c, nz=nz, out_channels=1).eval()
    with torch.no_grad():
        compressor.conv[0].weight.zero_()
        compressor.conv[0].weight[0, 1 * nz + 2, 1, 1] = 1.0  # centre tap of channel c=1, level z=2
    volume = torch.randn(2, c, nz, 5, 7)
    expected = F.relu(volume[:, 1, 2]) / math.sqrt(1 + compressor.conv[1].eps)
    torch.testing.assert_close(compressor(volume)[:, 0], expected)


@pytest.mark.parametrize("shape", [(2, 6, 4, 8), (2, 5, 4, 8, 8), (2, 6, 3, 8, 8)])
def test_zcompressor_rejects_bad_shape(shape):
    with pytest.raises(ValueError, match="B x C x Z x Y x X"):
        ZCompressor(in_channels=6, nz=4, out_channels=10)(torch.randn(*shape))


# ------------------------------------------------------------------------------------ decoder


@pytest.mark.parametrize("size", [(45, 30), (8, 8), (9, 13), (31, 64)])
def test_decoder_keeps_the_bev_size(size):
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16)
    out = decoder(torch.randn(2, 12, *size))
    assert decoder.out_channels == 16
    assert out.shape == (2, 16, *size)


def test_decoder_gradients_reach_stem_and_offset_convs():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16)
    decoder(torch.randn(1, 12, 20, 27)).square().mean().backward()
    assert_grad_reaches(decoder.stem[0].weight)
    for fuse in (decoder.fuse0, decoder.fuse1, decoder.fuse2):
        assert_grad_reaches(fuse.offset.weight)
        assert_grad_reaches(fuse.deform.weight)


@pytest.mark.parametrize("shape", [(1, 12, 7, 20), (1, 12, 20, 5), (1, 11, 20, 20)])
def test_decoder_rejects_bad_input(shape):
    with pytest.raises(ValueError, match="BEV size|B x 12"):
        ResNetBEVDecoder(in_channels=12)(torch.randn(*shape))


def plain_conv_bn_relu(block: DeformFusion, x_padded: torch.Tensor) -> torch.Tensor:
    """Reference: an ordinary unpadded 3x3 conv with the block's weights, then its BN (eval) and ReLU."""
    bn = block.bn
    y = F.conv2d(x_padded, block.deform.weight, block.deform.bias)
    return F.relu(F.batch_norm(y, bn.running_mean, bn.running_var, bn.weight, bn.bias, False, 0.0, bn.eps))


def test_deform_fusion_starts_as_a_plain_conv():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16).eval()
    for fuse in (decoder.fuse0, decoder.fuse1, decoder.fuse2):
        x = torch.randn(2, fuse.deform.in_channels, 9, 14)
        with torch.no_grad():
            reference = plain_conv_bn_relu(fuse, F.pad(x, (1, 1, 1, 1)))
            torch.testing.assert_close(fuse(x), reference, rtol=1e-4, atol=1e-4)


def test_deform_fusion_offsets_shift_the_sampling():
    """An offset of +1 in x on every tap samples the input one cell to the right."""
    block = DeformFusion(5, 4).eval()
    with torch.no_grad():
        block.offset.bias[1::2] = 1.0  # channels 2k are dy, 2k+1 are dx
    x = torch.randn(1, 5, 8, 11)
    # tap (a, b) of output (i, j) reads x(i + a - 1, j + b): pad one row each side, two columns right
    shifted = F.pad(x, (0, 2, 1, 1))
    with torch.no_grad():
        torch.testing.assert_close(block(x), plain_conv_bn_relu(block, shifted), rtol=1e-4, atol=1e-4)


def test_decoder_runs_under_bf16_autocast():
    decoder = ResNetBEVDecoder(in_channels=12, out_channels=16).eval()
    bev = torch.randn(1, 12, 21, 34)
    with torch.no_grad():
        reference = decoder(bev)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            low = decoder(bev)
    assert relative_error(low, reference) < 0.05


# -------------------------------------------------------------------------------------- heads


def test_heads_shapes_and_gradient():
    heads = DetectionHeads(bev_channels=16, image_channels=8)
    bev = heads.forward_bev(torch.randn(2, 16, 11, 7))
    assert bev["center"].shape == (2, 1, 11, 7) and bev["offset"].shape == (2, 2, 11, 7)
    img = heads.forward_image(torch.randn(6, 8, 12, 20))
    assert img["img_center"].shape == (6, 1, 12, 20) and img["img_foot"].shape == (6, 1, 12, 20)
    (bev["center"].sum() + bev["offset"].sum() + img["img_center"].sum() + img["img_foot"].sum()).backward()
    for head in (heads.bev_center, heads.bev_offset, heads.img_center, heads.img_foot):
        assert_grad_reaches(head.hidden.weight)


def test_heads_without_image_channels_have_no_image_heads():
    heads = DetectionHeads(bev_channels=16, image_channels=None)
    assert not hasattr(heads, "img_center") and not hasattr(heads, "img_foot")
    with pytest.raises(ValueError, match="image"):
        heads.forward_image(torch.randn(2, 8, 4, 4))


def test_heatmap_bias_gives_about_ten_percent_at_init():
    heads = DetectionHeads(bev_channels=16, image_channels=8)
    for head in (heads.bev_center, heads.img_center, heads.img_foot):
        assert abs(torch.sigmoid(head.out.bias).item() - 0.1) < 0.002
    torch.testing.assert_close(heads.bev_offset.out.bias, torch.zeros(2))
    scores = torch.sigmoid(heads.forward_bev(0.1 * torch.randn(1, 16, 32, 32))["center"])
    assert abs(scores.mean().item() - 0.1) < 0.03


def test_centernet_head_bias_argument():
    head = CenterNetHead(4, 3, hidden=5, bias=0.7)
    assert head(torch.randn(2, 4, 6, 6)).shape == (2, 3, 6, 6)
    torch.testing.assert_close(head.out.bias, torch.full((3,), 0.7))


# ------------------------------------------------------------------------------------- losses


def numpy_focal(logits: np.ndarray, target: np.ndarray) -> float:
    """CenterNet's focal loss written out: alpha 2, beta 4, p clipped to [1e-4, 1 - 1e-4]."""
    p = np.clip(1.0 / (1.0 + np.exp(-logits.astype(np.float64))), 1e-4, 1 - 1e-4)
    pos = target == 1.0
    per_cell = np.where(pos, -((1 - p) ** 2) * np.log(p), -((1 - target) ** 4) * p**2 * np.log(1 - p))
    return float(per_cell.sum() / max(1, pos.sum()))


def test_focal_loss_hand_case():
    # one positive and one plain negative, both at logit 0 (p = 1/2): 2 * (1/4) log 2, one positive
    logits = torch.zeros(1, 1, 1, 2)
    target = torch.tensor([[[[1.0, 0.0]]]])
    assert focal_loss(logits, target).item() == pytest.approx(0.5 * math.log(2), rel=1e-6)


@pytest.mark.parametrize("case", ["mixed", "no_positive", "extreme"])
def test_focal_loss_matches_numpy(case):
    rng = np.random.default_rng(1)
    logits = rng.normal(0, 2, size=(2, 1, 3, 4)).astype(np.float32)
    target = rng.uniform(0, 0.9, size=(2, 1, 3, 4)).astype(np.float32)
    if case != "no_positive":
        target[0, 0, 1, 2] = target[1, 0, 0, 0] = target[1, 0, 2, 3] = 1.0
    if case == "extreme":
        logits[0, 0, 1, 2] = -60.0  # positive far below the clamp
        logits[0, 0, 0, 0] = 60.0  # negative far above it
    logits_t = torch.from_numpy(logits).requires_grad_()
    loss = focal_loss(logits_t, torch.from_numpy(target))
    assert loss.item() == pytest.approx(numpy_focal(logits, target), rel=1e-5)
    loss.backward()
    assert torch.isfinite(logits_t.grad).all()


def test_focal_loss_rejects_shape_mismatch():
    with pytest.raises(ValueError, match="shape"):
        focal_loss(torch.zeros(1, 1, 4, 4), torch.zeros(1, 4, 4))


def test_offset_l1_hand_case():
    pred = torch.arange(2 * 2 * 3, dtype=torch.float32).view(1, 2, 2, 3) / 10  # dx: 0..0.5, dy: 0.6..1.1
    target = torch.tensor([[[0.1, 0.5], [0.0, 0.0], [0.3, 1.0]]])
    index = torch.tensor([[4, 99, 0]])  # (iy, ix) = (1, 1); ignored; (0, 0)
    mask = torch.tensor([[True, False, True]])
    # cell 4: pred (0.4, 1.0) vs (0.1, 0.5) -> 0.3 + 0.5; cell 0: pred (0.0, 0.6) vs (0.3, 1.0) -> 0.3 + 0.4
    expected = (0.3 + 0.5 + 0.3 + 0.4) / 4
    assert offset_l1(pred, target, index, mask).item() == pytest.approx(expected, rel=1e-6)


def test_offset_l1_empty_mask_is_zero_and_differentiable():
    pred = torch.randn(2, 2, 4, 5, requires_grad=True)
    loss = offset_l1(pred, torch.randn(2, 3, 2), torch.full((2, 3), -7), torch.zeros(2, 3, dtype=torch.bool))
    assert loss.item() == 0.0
    loss.backward()
    torch.testing.assert_close(pred.grad, torch.zeros_like(pred))


def test_offset_l1_rejects_masked_index_off_the_map():
    with pytest.raises(ValueError, match="outside"):
        offset_l1(torch.zeros(1, 2, 4, 5), torch.zeros(1, 1, 2), torch.tensor([[20]]), torch.tensor([[True]]))


def test_detection_loss_weights_terms_and_flattens_views():
    b, v, y, x, h, w = 2, 3, 6, 5, 4, 8
    rng = np.random.default_rng(2)
    heatmap = rng.uniform(0, 0.9, size=(b, 1, y, x)).astype(np.float32)
    heatmap[0, 0, 2, 3] = heatmap[1, 0, 5, 0] = 1.0
    img_target = rng.uniform(0, 0.9, size=(b, v, 1, h, w)).astype(np.float32)
    img_target[1, 2, 0, 3, 7] = 1.0
    outputs = {
        "center": torch.randn(b, 1, y, x),
        "offset": torch.randn(b, 2, y, x),
        "img_center": torch.randn(b * v, 1, h, w),
        "img_foot": torch.randn(b * v, 1, h, w),
    }
    batch = {
        "heatmap": torch.from_numpy(heatmap),
        "offset": torch.rand(b, 4, 2),
        "offset_index": torch.randint(0, y * x, (b, 4)),
        "offset_mask": torch.tensor([[True, True, False, False], [True, False, False, False]]),
        "img_center_heatmap": torch.from_numpy(img_target),
    }
    terms = DetectionLoss(w_center=2.0, w_offset=0.5, w_img_center=3.0, w_img_foot=7.0)(outputs, batch)
    assert set(terms) == {"center", "offset", "img_center", "loss"}  # no foot target -> no foot term
    assert terms["center"].item() == pytest.approx(numpy_focal(outputs["center"].numpy(), heatmap), rel=1e-5)
    img_expected = numpy_focal(outputs["img_center"].numpy(), img_target.reshape(b * v, 1, h, w))
    assert terms["img_center"].item() == pytest.approx(img_expected, rel=1e-5)
    expected = offset_l1(outputs["offset"], batch["offset"], batch["offset_index"], batch["offset_mask"])
    assert terms["offset"].item() == pytest.approx(expected.item())
    weighted = 2.0 * terms["center"] + 0.5 * terms["offset"] + 3.0 * terms["img_center"]
    assert terms["loss"].item() == pytest.approx(weighted.item(), rel=1e-6)


def test_detection_loss_with_learned_uncertainty_and_per_view_image_terms():
    """TrackTacular's form: 10 e^-s L + s for centre and offset (s learned, from 0), image terms / V."""
    b, v, y, x, h, w = 1, 4, 5, 5, 4, 4
    heatmap = torch.zeros(b, 1, y, x)
    heatmap[0, 0, 2, 2] = 1.0
    img = torch.zeros(b, v, 1, h, w)
    img[0, 1, 0, 1, 1] = 1.0
    outputs = {"center": torch.randn(b, 1, y, x), "offset": torch.randn(b, 2, y, x), "img_center": torch.randn(b * v, 1, h, w)}
    batch = {"images": torch.zeros(b, v, 3, 16, 16), "heatmap": heatmap, "offset": torch.rand(b, 2, 2),
             "offset_index": torch.tensor([[12, 3]]), "offset_mask": torch.tensor([[True, True]]), "img_center_heatmap": img}
    loss = DetectionLoss(w_center=10.0, w_offset=10.0, learned_uncertainty=True, image_per_view=True)
    assert sorted(n for n, _ in loss.named_parameters()) == ["log_variance.center", "log_variance.offset"]
    plain = DetectionLoss()(outputs, batch)
    terms = loss(outputs, batch)
    assert terms["img_center"].item() == pytest.approx(plain["img_center"].item() / v, rel=1e-6)
    at_zero = 10 * plain["center"] + 10 * plain["offset"] + plain["img_center"] / v  # e^0 = 1, s = 0
    assert terms["loss"].item() == pytest.approx(at_zero.item(), rel=1e-6)
    with torch.no_grad():
        loss.log_variance["center"].fill_(math.log(2.0))
    moved = 5 * plain["center"] + math.log(2.0) + 10 * plain["offset"] + plain["img_center"] / v
    terms = loss(outputs, batch)
    assert terms["loss"].item() == pytest.approx(moved.item(), rel=1e-6)
    terms["loss"].backward()
    assert loss.log_variance["center"].grad is not None  # the weights are learned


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


def test_detection_loss_without_image_outputs_has_bev_terms_only():
    batch = {
        "heatmap": torch.zeros(1, 1, 4, 4),
        "offset": torch.zeros(1, 2, 2),
        "offset_index": torch.zeros(1, 2, dtype=torch.long),
        "offset_mask": torch.zeros(1, 2, dtype=torch.bool),
        "img_center_heatmap": torch.zeros(1, 2, 1, 4, 4),
        "img_foot_heatmap": torch.zeros(1, 2, 1, 4, 4),
    }
    outputs = {"center": torch.zeros(1, 1, 4, 4, requires_grad=True), "offset": torch.zeros(1, 2, 4, 4)}
    terms = DetectionLoss()(outputs, batch)
    assert set(terms) == {"center", "offset", "loss"}
    terms["loss"].backward()
    assert outputs["center"].grad is not None


@pytest.mark.parametrize("size", [(9, 13), (20, 8)])
def test_sampled_deform_conv_equals_torchvision(size):
    """The CPU kernel against torchvision.ops.deform_conv2d: values and all three gradients."""
    from torchvision.ops import deform_conv2d

    from pvhdet.models.deform import deform_conv2d_sampled

    torch.manual_seed(0)
    x = torch.randn(2, 5, *size, dtype=torch.float64, requires_grad=True)
    offset = (3 * torch.randn(2, 18, *size, dtype=torch.float64)).requires_grad_(True)  # many taps land outside
    weight = torch.randn(4, 5, 3, 3, dtype=torch.float64, requires_grad=True)
    ref = deform_conv2d(x, offset, weight, padding=1)
    ours = deform_conv2d_sampled(x, offset, weight)
    torch.testing.assert_close(ours, ref, rtol=1e-9, atol=1e-9)
    g_ref = torch.autograd.grad(ref.square().sum(), [x, offset, weight])
    g_ours = torch.autograd.grad(ours.square().sum(), [x, offset, weight])
    for a, b in zip(g_ours, g_ref):
        torch.testing.assert_close(a, b, rtol=1e-7, atol=1e-7)
