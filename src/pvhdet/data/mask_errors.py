"""A silhouette error model applied when masks are loaded, so ablations need no regeneration.

:class:`MaskErrorModel` turns a clean mask (e.g. ``rendered`` or ``boxes``) into one with the
kinds of errors a person segmenter makes, in this order:

1. **misses**: each visible person (finite box row) is dropped with probability ``miss_prob``;
   a dropped person's pixels (the mask inside its box, except pixels inside boxes of people
   who are kept) are set to 0;
2. **boundary error**: ONE signed radius per image, ``r ~ Normal(erode_dilate_px,
   erode_dilate_std_px)``, rounded to whole pixels: ``r > 0`` dilates the whole mask (grey
   dilation over the pixel offsets ``dx^2 + dy^2 <= r^2``), ``r < 0`` erodes it. Sampled per
   image, not per person, so overlapping people need no arbitration;
3. **false positives**: ``Poisson(false_positive_rate)`` upright elliptical blobs of value 1,
   uniformly placed, height ``fp_blob_size * H * U(0.5, 1.5)`` and width 0.4 x height;
4. **blur**: Gaussian of ``blur_sigma`` pixels (the soft edges of upsampled mask heads).

Pixel quantities are in mask pixels; ``boxes`` are extents in mask pixels, as
:func:`pvhdet.data.box_pixels.scale_boxes` makes them from the annotation boxes. With every
strength at zero the call returns ``mask`` itself, untouched.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.data.box_pixels import box_slices

REFERENCE_HEIGHT = 1080  # image rows the preset pixel values are stated for (Wildtrack, MultiviewX)
FP_ASPECT = 0.4  # width / height of a false-positive blob (person-like)


def _region_mask(boxes: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """bool H x W: the pixels the N x 4 extents overlap."""
    out = np.zeros(size, dtype=bool)
    for box in boxes:
        region = box_slices(box, size)
        if region is not None:
            out[region] = True
    return out


def _disc(radius: int) -> np.ndarray:
    """uint8 (2r+1) x (2r+1) structuring element: offsets with dx^2 + dy^2 <= r^2."""
    d = np.arange(-radius, radius + 1)
    return (d[:, None] ** 2 + d[None, :] ** 2 <= radius**2).astype(np.uint8)


@dataclass(frozen=True)
class MaskErrorModel:
    """Silhouette errors (see the module docstring for what each field does and in what order).

    ``seed`` seeds :meth:`generator`, which derives reproducible streams, e.g. one per
    ``(frame, view)``; ``__call__`` uses ``generator()`` when no ``rng`` is given.
    """

    miss_prob: float = 0.0  # probability that a visible person is missing from the mask
    erode_dilate_px: float = 0.0  # signed mean boundary shift per image, pixels (> 0 dilates)
    erode_dilate_std_px: float = 0.0  # spread of that shift over images, pixels
    blur_sigma: float = 0.0  # Gaussian sigma, pixels
    false_positive_rate: float = 0.0  # expected false-positive blobs per image
    fp_blob_size: float = 0.1  # blob height as a fraction of the image height
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0.0 <= self.miss_prob <= 1.0:
            raise ValueError(f"miss_prob must be in [0, 1], got {self.miss_prob}")
        for name in ("erode_dilate_std_px", "blur_sigma", "false_positive_rate"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        if not self.fp_blob_size > 0.0:
            raise ValueError(f"fp_blob_size must be > 0 (a fraction of the image height), got {self.fp_blob_size}")

    @property
    def is_identity(self) -> bool:
        """True when every strength is zero (the model changes nothing)."""
        strengths = (self.miss_prob, self.erode_dilate_px, self.erode_dilate_std_px, self.blur_sigma, self.false_positive_rate)
        return not any(strengths)

    def generator(self, *keys: int) -> np.random.Generator:
        """A generator seeded by ``(seed, *keys)``: same keys, same errors."""
        return np.random.default_rng([self.seed, *keys])

    @classmethod
    def preset(cls, name: str, image_height: int = REFERENCE_HEIGHT, seed: int = 0) -> MaskErrorModel:
        """A named model; pixel values are scaled from 1080 rows to ``image_height``.

        ``"none"``: no errors. ``"maskrcnn_like"``: COCO-trained Mask R-CNN on crowded,
        surveillance-height views. The numbers are ESTIMATES built from published detector
        behaviour, not a fit to Mask R-CNN output on Wildtrack or MultiviewX:

        - ``miss_prob = 0.2``. CityPersons log-average miss rates (MR^-2, FPPI 1e-2..1) of a
          crowd-tuned Faster R-CNN (Repulsion Loss, Wang et al., CVPR 2018) are 13.2 %
          (reasonable), 16.8 % (partial occlusion) and 56.9 % (heavy occlusion); on CrowdHuman
          (Shao et al., arXiv:1805.00123) a ResNet-50-FPN Faster R-CNN reaches full-body AP
          84.95 with mMR 50.49 % (both as listed on Papers with Code). Assuming about one person in five is heavily occluded in a
          Wildtrack-like view: 0.8 x 0.15 + 0.2 x 0.57 = 0.23, rounded down to 0.2 because a
          person hidden behind another is still partly covered by the occluder's mask. MR^-2 is
          not the miss rate at a 0.5 score threshold, and those detectors were trained on
          pedestrian data, COCO's was not: the value is an estimate.
        - ``false_positive_rate = 0.3`` blobs per image, ``fp_blob_size = 0.1``: the MR^-2 range
          is 0.01..1 false positives per image; a 0.5 score threshold is assumed to sit near its
          log-middle (about 0.1..0.3). The PVH paper itself reports that Mask R-CNN
          "occasionally misidentifies non-pedestrians as pedestrians". Estimate.
        - ``erode_dilate_px = 0``, ``erode_dilate_std_px = 2``, ``blur_sigma = 1.5`` at 1080 rows:
          torchvision's ``MaskRCNN_ResNet50_FPN_V2_Weights.COCO_V1`` scores COCO val2017 box
          mAP 47.4 but mask mAP 41.8 (all 80 classes; its weights' metadata), a gap that is the
          cost of the mask itself, i.e. of its boundary. The 28 x 28 mask head (cells of about
          4 x 9 px on a 100 x 250 px person) places that boundary to a few pixels and softens
          it by bilinear upsampling. No source found for a systematic dilation or erosion, so
          the mean is 0. Estimates.
        """
        if name == "none":
            return cls(seed=seed)
        if name == "maskrcnn_like":
            s = image_height / REFERENCE_HEIGHT
            return cls(
                miss_prob=0.2,
                erode_dilate_px=0.0,
                erode_dilate_std_px=2.0 * s,
                blur_sigma=1.5 * s,
                false_positive_rate=0.3,
                fp_blob_size=0.1,
                seed=seed,
            )
        raise ValueError(f"unknown mask error preset {name!r}; expected 'none' or 'maskrcnn_like'")

    def __call__(self, mask: np.ndarray, boxes: np.ndarray, rng: np.random.Generator | None = None) -> np.ndarray:
        """Degrade ``mask`` (float H x W in [0, 1]) given the people's ``boxes`` (N x 4 extents, NaN rows = not visible).

        Returns a new float32 H x W array in [0, 1], or ``mask`` itself when :attr:`is_identity`.
        """
        mask = np.asarray(mask)
        boxes = np.asarray(boxes, dtype=np.float64)
        boxes = boxes.reshape(0, 4) if boxes.size == 0 else boxes
        if mask.ndim != 2 or not np.issubdtype(mask.dtype, np.floating):
            raise ValueError(f"mask must be a float H x W array, got {mask.dtype} with shape {mask.shape}")
        if boxes.ndim != 2 or boxes.shape[1] != 4:
            raise ValueError(f"boxes must be N x 4 extents in mask pixels, got shape {boxes.shape}")
        if self.is_identity:
            return mask
        rng = self.generator() if rng is None else rng
        size = mask.shape
        out = mask.astype(np.float32, copy=True)
        if self.miss_prob:
            visible = np.isfinite(boxes).all(axis=1)  # N
            dropped = visible & (rng.random(len(boxes)) < self.miss_prob)
            zero = _region_mask(boxes[dropped], size) & ~_region_mask(boxes[visible & ~dropped], size)
            out[zero] = 0.0
        if self.erode_dilate_px or self.erode_dilate_std_px:
            radius = int(np.rint(rng.normal(self.erode_dilate_px, self.erode_dilate_std_px)))
            if radius > 0:
                out = cv2.dilate(out, _disc(radius))
            elif radius < 0:
                out = cv2.erode(out, _disc(-radius))
        if self.false_positive_rate:
            blobs = np.zeros(size, dtype=np.uint8)
            for _ in range(rng.poisson(self.false_positive_rate)):
                height = self.fp_blob_size * size[0] * rng.uniform(0.5, 1.5)
                centre = (int(rng.uniform(0, size[1])), int(rng.uniform(0, size[0])))
                axes = (max(int(round(FP_ASPECT * height / 2)), 1), max(int(round(height / 2)), 1))
                cv2.ellipse(blobs, centre, axes, 0.0, 0.0, 360.0, 255, thickness=-1)
            out = np.maximum(out, blobs.astype(np.float32) / 255.0)
        if self.blur_sigma:
            out = cv2.GaussianBlur(out, (0, 0), self.blur_sigma)
        return np.clip(out, 0.0, 1.0)
