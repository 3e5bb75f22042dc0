"""Per-view photometric augmentation: hand-worked steps, off = identity, on changes only the
images (one set of draws per view, reproducible per seed), and only in the DataModule's training data."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from pvhdet.data.augment import Augmentation, ViewTransform
from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.data.photometric import PRESETS, Photometric, PhotometricParams, apply_params, random_filter, view_generator
from pvhdet.errors import ConfigError
from pvhdet.simulator import synthesize

OFF = Photometric(**dict.fromkeys(Photometric.__dataclass_fields__, 0))
NEUTRAL = PhotometricParams(
    blur_sigma=0.0, gains=np.ones(3, np.float32), noise_std=0.0, gamma=1.0, contrast=1.0, saturation=1.0, hue_turns=0.0, jpeg_quality=0
)


@pytest.fixture(scope="module")
def ring(tmp_path_factory):
    """Two frames of a 3-camera synthetic ring rig with rendered masks."""
    root = tmp_path_factory.mktemp("photometric") / "ring"
    synthesize("ring", root, frames=2, image_scale=0.15, ring_cameras=3, workers=1, progress=False)
    index = load_index(root, resolve_layout(root, "generic"))
    return index


def frames_of(index, **kwargs) -> MultiviewFrames:
    spec = TargetSpec(index.layout.grid.with_cell(0.4), image_stride=4)
    return MultiviewFrames(index, index.frames, (64, 112), spec, silhouette_source="rendered", mask_targets="rendered", seed=3, **kwargs)


def test_the_steps_do_what_the_docstring_says():
    """Worked by hand on flat colours: a red gain of 2 doubles red (clipped at 255); a third of a
    turn of hue takes pure red to pure green; saturation 0 leaves the BT.601 grey; JPEG at quality
    95 keeps a smooth image within a few levels."""
    rng = np.random.default_rng(0)
    flat = np.full((8, 8, 3), (100, 50, 200), np.uint8)
    doubled = apply_params(flat, replace(NEUTRAL, gains=np.array([2.0, 1.0, 1.0], np.float32)), rng)
    assert (doubled == (200, 50, 200)).all()
    red = np.zeros((8, 8, 3), np.uint8)
    red[..., 0] = 255
    assert (apply_params(red, replace(NEUTRAL, hue_turns=1 / 3), rng) == (0, 255, 0)).all()
    grey = round(0.299 * 100 + 0.587 * 50 + 0.114 * 200)
    assert np.abs(apply_params(flat, replace(NEUTRAL, saturation=0.0), rng).astype(int) - grey).max() <= 1
    ramp = np.repeat(np.linspace(0, 255, 32, dtype=np.uint8)[None, :, None], 32, axis=0).repeat(3, axis=2)
    jpeg = apply_params(ramp, replace(NEUTRAL, jpeg_quality=95), rng)
    assert np.abs(jpeg.astype(int) - ramp).max() <= 6
    noise = np.random.default_rng(2).integers(0, 256, (12, 20, 3), dtype=np.uint8)
    assert (apply_params(noise, NEUTRAL, rng) == noise).all()


def test_off_is_the_identity_and_config_errors_name_the_option():
    image = np.random.default_rng(1).integers(0, 256, (16, 16, 3), dtype=np.uint8)
    assert OFF.is_identity and OFF.apply(image, (-0.5, -0.5, 15.5, 15.5), np.random.default_rng(0)) is image
    assert Photometric.from_config(None) is None and Photometric.from_config(False) is None
    assert Photometric.from_config(True) == PRESETS["default"] == Photometric()
    assert Photometric.from_config("strong").noise > Photometric().noise
    assert Photometric.from_config({"noise": 0.05}) == replace(Photometric(), noise=0.05)
    with pytest.raises(ConfigError, match="data.photometric: unknown preset 'loud'"):
        Photometric.from_config("loud")
    with pytest.raises(ConfigError, match="data.photometric: unknown option.*brightness"):
        Photometric.from_config({"brightness": 0.2})
    with pytest.raises(ConfigError, match="data.photometric.noise must be >= 0"):
        Photometric.from_config({"noise": -0.1})


def test_only_the_content_of_a_padded_view_changes():
    """A view smaller than the network input is zero padded: the padding stays zero."""
    tf = ViewTransform(resized=(24, 40), x0=-4, y0=-8, out=(32, 48))
    image = tf.apply_image(np.full((24, 40, 3), 120, np.uint8))
    out = PRESETS["strong"].apply(image, tf.content_box(), np.random.default_rng(5))
    outside = np.ones(out.shape[:2], bool)
    outside[8:32, 4:44] = False
    assert (out[outside] == 0).all() and (out[~outside] != 120).any()


def test_on_changes_images_never_masks_targets_or_cameras(ring):
    """The same frames with and without photometric augmentation (and the same geometric one):
    every entry but the images is identical, and every view's image changed."""
    aug = Augmentation((0.8, 1.2))
    plain, augmented = frames_of(ring, augmentation=aug), frames_of(ring, augmentation=aug, photometric=PRESETS["strong"])
    for i in range(len(plain)):
        a, b = plain[(i, 2)], augmented[(i, 2)]
        assert a.keys() == b.keys()
        for key in a:
            if key != "images":
                assert torch.equal(a[key], b[key]), key
        assert all(not torch.equal(a["images"][v], b["images"][v]) for v in range(3))
    off = frames_of(ring, augmentation=aug, photometric=OFF)
    assert torch.equal(off[(0, 2)]["images"], plain[(0, 2)]["images"])


def test_views_draw_their_own_exposure_reproducibly_per_seed(ring):
    """Exposure only: each view's image is the plain one times its own gain (estimated on the
    unclipped pixels, within the +-0.5 log range); the gains differ between views, are the same
    for the same (seed, epoch, frame, view) and change with the epoch and the seed."""
    exposure = replace(OFF, exposure=0.5)
    plain = frames_of(ring)[(0, 0)]["images"]

    def gains(epoch: int, seed: int = 3) -> np.ndarray:
        ds = frames_of(ring, photometric=exposure)
        ds.seed = seed
        images = ds[(0, epoch)]["images"]
        out = []
        for v in range(3):
            x, y = plain[v].numpy().ravel(), images[v].numpy().ravel()
            ok = (x > 0.1) & (y < 0.95)
            out.append(float(np.median(y[ok] / x[ok])))
        return np.array(out)

    g = gains(0)
    assert np.all((g > np.exp(-0.5) - 0.02) & (g < np.exp(0.5) + 0.02)), g
    assert np.ptp(g) > 0.02, g  # independent per view
    np.testing.assert_array_equal(g, gains(0))
    assert np.abs(g - gains(1)).max() > 0.02 and np.abs(g - gains(0, seed=4)).max() > 0.02
    drawn = np.array([exposure.sample(view_generator(3, 0, ring.frames[0], v)).gains[0] for v in range(3)])
    np.testing.assert_allclose(g, drawn, atol=0.02)  # the gains the views' own generators draw


def test_random_filter_by_hand_and_on_its_own_stream():
    """Worked by hand: a 1 x 1 kernel that negates each channel, moved back to the channel's mean
    and spread, is the image mirrored about its mean; mixed half and half with the image, every
    pixel is its channel's mean. An identity kernel with nothing kept gives the image back. The
    filter's draws come from their own stream: every other parameter is drawn as without it."""
    x = np.random.default_rng(4).uniform(0.2, 0.8, (9, 11, 3)).astype(np.float32)
    negate = -np.eye(3, dtype=np.float32)[:, :, None, None]  # 3 x 3 x 1 x 1
    np.testing.assert_allclose(random_filter(x, negate, 0.0), 2 * x.mean((0, 1)) - x, atol=1e-5)
    np.testing.assert_allclose(random_filter(x, negate, 0.5), np.broadcast_to(x.mean((0, 1)), x.shape), atol=1e-5)
    np.testing.assert_allclose(random_filter(x, np.eye(3, dtype=np.float32)[:, :, None, None], 0.0), x, atol=1e-5)
    flat = np.full((6, 6, 3), 0.25, np.float32)  # a flat image stays flat at its mean whatever the kernel
    np.testing.assert_allclose(random_filter(flat, np.random.default_rng(0).standard_normal((3, 3, 5, 5)).astype(np.float32), 0.3), flat, atol=1e-6)

    on, off = PRESETS["strong_random_filter"], PRESETS["strong"]
    sizes, drawn = set(), 0
    for view in range(200):
        a, b = on.sample(view_generator(0, 0, 7, view)), off.sample(view_generator(0, 0, 7, view))
        assert b.filter_kernel is None
        assert (a.blur_sigma, a.noise_std, a.gamma, a.jpeg_quality) == (b.blur_sigma, b.noise_std, b.gamma, b.jpeg_quality)
        np.testing.assert_array_equal(a.gains, b.gains)
        if a.filter_kernel is not None:
            drawn += 1
            k = a.filter_kernel.shape[-1]
            assert a.filter_kernel.shape == (3, 3, k, k) and 0.0 <= a.filter_keep <= 1.0
            sizes.add(k)
    assert 70 <= drawn <= 130 and sizes == {1, 3, 5, 7}, (drawn, sizes)  # half the views; every odd size up to 7
    with pytest.raises(ConfigError, match="random_filter_size must be odd"):
        Photometric(random_filter_prob=0.5, random_filter_size=4)
    with pytest.raises(ConfigError, match="random_filter_prob is a probability"):
        Photometric(random_filter_prob=1.5)
