"""Per-view photometric augmentation: the exposure, colour, sharpness, noise and compression
differences between real cameras, drawn independently for every training view.

It acts on a view's network-input image after its geometric transform (:mod:`pvhdet.data.augment`),
and only on the image's real content (the zero padding of a crop stays zero): silhouettes,
targets and cameras are untouched. One view's parameters are drawn by :meth:`Photometric.sample`
from the generator :func:`view_generator` seeds with ``(seed, epoch, frame, view)``, a stream of
its own, so a run is reproducible and switching this on does not change the geometric draws.

In this order, on RGB in [0, 1] (``U(a, b)`` uniform, every strength 0 = that step off):

0. **random filter** (texture and colour mixing the renderer does not make; RandConv, Xu et al.,
   ICLR 2021): with probability ``random_filter_prob`` the image is filtered by a random
   3 -> 3 channel kernel of k x k, k uniform over the odd sizes 1 .. ``random_filter_size``, N(0, 1) weights;
   each filtered channel moved to the mean and standard deviation of the same input channel
   (so the weights' scale does not matter), and mixed back: ``a x + (1 - a) filtered``,
   ``a = U(0, 1)``. Drawn from a stream of its own (``rng.spawn``), so switching it on leaves
   every other step's draws as they were;
1. **blur** (optics, focus): with probability ``blur_prob`` a Gaussian of sigma
   ``U(0.3, blur_sigma)`` network-input pixels;
2. **exposure and white balance**: the image times ``exp(U(-exposure, exposure))`` and each
   channel times ``exp(U(-white_balance, white_balance))``;
3. **sensor noise**: Gaussian per pixel and channel, standard deviation ``U(0, noise)``;
4. **gamma**: ``x ** exp(U(-gamma, gamma))``;
5. **contrast**: ``m + (x - m) exp(U(-contrast, contrast))``, ``m`` the mean grey level;
6. **saturation**: ``g + (x - g) exp(U(-saturation, saturation))``, ``g`` the pixel's grey;
7. **hue**: the hue circle turned by ``U(-hue, hue)`` turns;
8. clipped to [0, 1] and quantised to 8 bits; with probability ``jpeg_prob`` JPEG-encoded and
   decoded at quality ``U{jpeg_quality, 95}``.

``data.photometric`` (:meth:`Photometric.from_config`): null / false (off), true or
``default``, ``strong``, ``strong_random_filter`` (``strong`` and the random filter on half the
views), or a dict of fields (the others keep the ``default`` preset's values).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import cv2
import numpy as np

from pvhdet.errors import ConfigError

STREAM = 1  # the photometric generators' key after (seed, epoch, frame); the geometric one has none
MIN_BLUR_SIGMA = 0.3  # below this a Gaussian blur changes next to nothing
MAX_JPEG_QUALITY = 95
GREY = np.array([0.299, 0.587, 0.114], np.float32)  # ITU-R BT.601 luma weights of R, G, B


def view_generator(seed: int, epoch: int, frame: int, view: int) -> np.random.Generator:
    """The generator of one view's photometric draws: a function of ``(seed, epoch, frame, view)`` alone."""
    return np.random.default_rng([seed, epoch, frame, STREAM, view])


@dataclass(frozen=True)
class PhotometricParams:
    """One view's drawn parameters (see the module docstring for what each does)."""

    blur_sigma: float  # 0: no blur
    gains: np.ndarray  # 3, exposure times white balance, R G B
    noise_std: float
    gamma: float
    contrast: float
    saturation: float
    hue_turns: float
    jpeg_quality: int  # 0: no JPEG round trip
    filter_kernel: np.ndarray | None = None  # 3 x 3 x k x k (output, input channel) random filter; None: off
    filter_keep: float = 1.0  # the original image's share of the mix with the filtered one


@dataclass(frozen=True)
class Photometric:
    """The strengths of the photometric steps; the field defaults are the ``default`` preset."""

    exposure: float = 0.3  # log-gain range of the whole image: x 0.74 .. 1.35
    white_balance: float = 0.1  # log-gain range per channel: x 0.90 .. 1.11
    contrast: float = 0.2  # log range of the contrast factor
    saturation: float = 0.3  # log range of the saturation factor
    hue: float = 0.02  # turns of the hue circle (0.02: +-7 degrees)
    gamma: float = 0.2  # log range of the gamma exponent
    blur_prob: float = 0.3
    blur_sigma: float = 1.0  # largest blur sigma, network-input pixels
    noise: float = 0.02  # largest noise standard deviation, in [0, 1] units
    jpeg_prob: float = 0.3
    jpeg_quality: int = 40  # lowest JPEG quality drawn
    random_filter_prob: float = 0.0
    random_filter_size: int = 7  # largest (odd) random filter size, network-input pixels

    def __post_init__(self) -> None:
        for f in fields(self):
            if not getattr(self, f.name) >= 0:
                raise ConfigError(f"data.photometric.{f.name} must be >= 0, got {getattr(self, f.name)}")
        for name in ("blur_prob", "jpeg_prob", "random_filter_prob"):
            if getattr(self, name) > 1:
                raise ConfigError(f"data.photometric.{name} is a probability, got {getattr(self, name)}")
        if self.jpeg_prob and not 1 <= self.jpeg_quality <= MAX_JPEG_QUALITY:
            raise ConfigError(f"data.photometric.jpeg_quality must be in 1..{MAX_JPEG_QUALITY}, got {self.jpeg_quality}")
        if self.random_filter_prob and self.random_filter_size % 2 != 1:
            raise ConfigError(f"data.photometric.random_filter_size must be odd when random_filter_prob > 0, got {self.random_filter_size}")
        if self.blur_prob and self.blur_sigma < MIN_BLUR_SIGMA:
            raise ConfigError(f"data.photometric.blur_sigma must be >= {MIN_BLUR_SIGMA} when blur_prob > 0, got {self.blur_sigma}")

    @classmethod
    def from_config(cls, value: bool | str | dict | None) -> Photometric | None:
        """``data.photometric``: None / False -> None (off); True -> ``default``; a preset name; or
        a dict of fields over the ``default`` preset. ConfigError for anything else."""
        if value is None or value is False:
            return None
        if value is True:
            return PRESETS["default"]
        if isinstance(value, str):
            if value not in PRESETS:
                raise ConfigError(f"data.photometric: unknown preset {value!r}; expected one of {', '.join(PRESETS)}, a dict of strengths or null")
            return PRESETS[value]
        if isinstance(value, dict):
            known = {f.name for f in fields(cls)}
            unknown = sorted(set(value) - known)
            if unknown:
                raise ConfigError(f"data.photometric: unknown option(s) {', '.join(unknown)}; expected some of {', '.join(sorted(known))}")
            return cls(**value)
        raise ConfigError(f"data.photometric must be null, true, a preset name or a dict of strengths, got {value!r}")

    @property
    def is_identity(self) -> bool:
        """True when every step is off (images come back unchanged)."""
        strengths = (self.exposure, self.white_balance, self.contrast, self.saturation, self.hue, self.gamma, self.noise)
        return not any(strengths) and not (self.blur_prob and self.blur_sigma) and not self.jpeg_prob and not self.random_filter_prob

    def sample(self, rng: np.random.Generator) -> PhotometricParams:
        """One view's parameters; draws the same numbers from ``rng`` whatever the strengths are
        (the random filter's come from a child stream, ``rng.spawn``, which leaves ``rng`` as it was)."""
        kernel, keep = None, 1.0
        child = rng.spawn(1)[0] if self.random_filter_prob else None
        if child is not None and child.random() < self.random_filter_prob:
            k = 2 * int(child.integers(0, self.random_filter_size // 2 + 1)) + 1
            kernel, keep = child.standard_normal((3, 3, k, k)).astype(np.float32), float(child.random())
        u = rng.uniform(-1.0, 1.0, size=9)  # exposure, 3 x white balance, gamma, contrast, saturation, hue, noise
        blur, jpeg = rng.random(2)
        blur_sigma = rng.uniform(MIN_BLUR_SIGMA, max(self.blur_sigma, MIN_BLUR_SIGMA))
        quality = int(rng.integers(min(self.jpeg_quality, MAX_JPEG_QUALITY), MAX_JPEG_QUALITY + 1))
        return PhotometricParams(
            blur_sigma=float(blur_sigma) if blur < self.blur_prob else 0.0,
            gains=np.exp(self.exposure * u[0] + self.white_balance * u[1:4]).astype(np.float32),
            noise_std=float(self.noise * (u[8] + 1.0) / 2.0),
            gamma=float(np.exp(self.gamma * u[4])),
            contrast=float(np.exp(self.contrast * u[5])),
            saturation=float(np.exp(self.saturation * u[6])),
            hue_turns=float(self.hue * u[7]),
            jpeg_quality=quality if jpeg < self.jpeg_prob else 0,
            filter_kernel=kernel,
            filter_keep=keep,
        )

    def apply(self, image: np.ndarray, content: tuple[float, float, float, float], rng: np.random.Generator) -> np.ndarray:
        """A new uint8 H x W x 3 RGB image: ``image`` with this view's draws from ``rng`` applied to
        its content ``(u0, v0, u1, v1)`` (pixel edges, as ``ViewTransform.content_box`` gives
        them); outside it the pixels are copied. Returns ``image`` itself when :attr:`is_identity`."""
        if self.is_identity:
            return image
        params = self.sample(rng)
        u0, v0, u1, v1 = (int(round(c + 0.5)) for c in content)  # content pixel index ranges
        out = image.copy()
        if u1 > u0 and v1 > v0:
            out[v0:v1, u0:u1] = apply_params(image[v0:v1, u0:u1], params, rng)
        return out


def apply_params(image: np.ndarray, p: PhotometricParams, rng: np.random.Generator) -> np.ndarray:
    """uint8 h x w x 3 RGB -> uint8 h x w x 3 RGB through the steps of the module docstring."""
    x = image.astype(np.float32) / 255.0
    if p.filter_kernel is not None:
        x = random_filter(x, p.filter_kernel, p.filter_keep)
    if p.blur_sigma:
        x = cv2.GaussianBlur(x, (0, 0), p.blur_sigma)
    x = x * p.gains
    if p.noise_std:
        x = x + rng.normal(0.0, p.noise_std, size=x.shape).astype(np.float32)
    x = np.clip(x, 0.0, 1.0) ** np.float32(p.gamma)
    grey = (x @ GREY)[..., None]  # h x w x 1
    x = grey.mean() + (x - grey.mean()) * np.float32(p.contrast)
    grey = (x @ GREY)[..., None]
    x = np.clip(grey + (x - grey) * np.float32(p.saturation), 0.0, 1.0)
    if p.hue_turns:
        hsv = cv2.cvtColor(x, cv2.COLOR_RGB2HSV)  # float32: H in [0, 360) degrees
        hsv[..., 0] = np.mod(hsv[..., 0] + 360.0 * p.hue_turns, 360.0)
        x = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)
    out = np.rint(np.clip(x, 0.0, 1.0) * 255.0).astype(np.uint8)
    if p.jpeg_quality:
        ok, encoded = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, p.jpeg_quality])
        if not ok:
            raise RuntimeError("OpenCV could not JPEG-encode a training image")
        out = cv2.cvtColor(cv2.imdecode(encoded, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    return out


def random_filter(x: np.ndarray, kernel: np.ndarray, keep: float) -> np.ndarray:
    """float32 h x w x 3 in [0, 1] -> ``keep x + (1 - keep) y`` clipped to [0, 1], where ``y``'s
    channel o is ``sum_i kernel[o, i] (*) x[..., i]`` (a correlation, edges reflected) moved to
    the mean and standard deviation of ``x[..., o]`` (a flat result stays at that mean)."""
    filtered = np.stack([sum(cv2.filter2D(x[..., i], -1, kernel[o, i], borderType=cv2.BORDER_REFLECT_101) for i in range(3)) for o in range(3)], -1)
    mean, std = x.mean((0, 1)), x.std((0, 1))
    f_mean, f_std = filtered.mean((0, 1)), filtered.std((0, 1))
    y = (filtered - f_mean) * np.where(f_std > 1e-6, std / np.maximum(f_std, 1e-6), 0.0) + mean
    return np.clip(keep * x + (1.0 - keep) * y, 0.0, 1.0).astype(np.float32)


STRONG = Photometric(
    exposure=0.5,
    white_balance=0.2,
    contrast=0.4,
    saturation=0.5,
    hue=0.05,
    gamma=0.4,
    blur_prob=0.5,
    blur_sigma=1.5,
    noise=0.04,
    jpeg_prob=0.5,
    jpeg_quality=20,
)
PRESETS: dict[str, Photometric] = {
    "default": Photometric(),
    "strong": STRONG,
    "strong_random_filter": replace(STRONG, random_filter_prob=0.5),  # strong + the random filter on half the views
}
