"""The per-frame multi-view sample: images, cameras, silhouettes and targets as one record, a
:class:`pvhdet.records.Batch` without its leading batch dimension (keys and shapes there)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import cv2
import numpy as np
import torch
from torch.utils.data import Dataset

from pvhdet.data.augment import NO_SHIFT, Augmentation, ViewTransform, identity_transform
from pvhdet.data.box_pixels import scale_boxes
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.images import read_image
from pvhdet.data.masks import read_mask, silhouette_path
from pvhdet.data.photometric import Photometric, view_generator
from pvhdet.data.targets import encode_bev_targets, encode_image_targets, encode_silhouette_target
from pvhdet.data.undistort import Undistorter, undistort_boxes
from pvhdet.errors import DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.records import Batch


@dataclass(frozen=True)
class NetworkView:
    """One view as the network sees it: the RGB uint8 H x W x 3 input image, its camera and the
    pixel-edge box ``(u0, v0, u1, v1)`` of its real image content (see ``ViewTransform.content_box``)."""

    image: np.ndarray
    camera: Camera
    content: tuple[float, float, float, float]


def network_view(image: np.ndarray, camera: Camera, tf: ViewTransform) -> NetworkView:
    """A stored BGR uint8 image of ``camera`` (any size of its aspect) through ``tf``."""
    return NetworkView(tf.apply_image(cv2.cvtColor(image, cv2.COLOR_BGR2RGB)), tf.apply_camera(camera), tf.content_box())


def stack_views(views: list[NetworkView]) -> dict[str, torch.Tensor]:
    """``images`` V x 3 x H x W in [0, 1], ``K``, ``cam_T_world``, ``depth_sign``, ``content``: the
    view entries of a sample (module docstring)."""
    return {
        "images": torch.from_numpy(np.stack([v.image for v in views])).permute(0, 3, 1, 2).float().div_(255.0),
        "K": torch.tensor(np.stack([v.camera.K for v in views]), dtype=torch.float32),
        "cam_T_world": torch.tensor(np.stack([v.camera.cam_T_world for v in views]), dtype=torch.float32),
        "depth_sign": torch.tensor([v.camera.depth_sign for v in views], dtype=torch.float32),
        "content": torch.tensor([v.content for v in views], dtype=torch.float32),
    }


@dataclass(frozen=True)
class TargetSpec:
    """How targets are drawn. ``bev`` is the BEV grid the model predicts on; the image heads'
    maps are at ``image_stride``, the silhouette head's at ``silhouette_stride``."""

    bev: WorldGrid
    bev_sigma_cells: float = 1.0
    image_stride: int = 4
    image_sigma: float = 1.0
    max_objects: int = 128
    silhouette_stride: int = 4


class MultiviewFrames(Dataset):
    """Frames ``frames`` of ``index`` as network samples (see the module docstring for the dict).

    ``mask_errors`` (e.g. a :class:`~pvhdet.data.mask_errors.MaskErrorModel`) degrades each
    stored silhouette given the people's boxes in mask pixels before the view transform.
    ``mask_targets``: the source whose clean masks become ``target_img_silhouette`` (the
    silhouette head's; None: not drawn). ``photometric`` changes each view's image after its
    geometric transform (:mod:`pvhdet.data.photometric`), nothing else.

    Cameras with lens distortion: their stored images, silhouettes and annotation boxes (all in
    the raw images' pixels) are undistorted first (:mod:`pvhdet.data.undistort`, maps built once
    per camera), so the sample's pinhole ``K`` holds for its images.

    ``frame_offset``: a sample's ``frame`` is ``frame_offset + `` its frame number (the id that
    tells apart the frames of several folders, :mod:`pvhdet.data.folders`); its randomness is keyed
    on that id.
    """

    def __init__(
        self,
        index: DatasetIndex,
        frames: list[int],
        input_size: tuple[int, int],
        targets: TargetSpec,
        augmentation: Augmentation | None = None,
        silhouette_source: str | None = None,
        mask_errors: Callable[[np.ndarray, np.ndarray, np.random.Generator], np.ndarray] | None = None,
        seed: int = 0,
        frame_offset: int = 0,
        mask_targets: str | None = None,
        photometric: Photometric | None = None,
    ) -> None:
        if index.image_paths is None:
            raise DatasetError(index.root / "Image_subsets", "this dataset has no images; training and inference need them")
        if input_size[0] % 16 or input_size[1] % 16:
            raise ValueError(f"input_size {input_size} must be divisible by 16")
        self.index = index
        self.frames = list(frames)
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.targets = targets
        self.augmentation = augmentation
        self.silhouette_source = silhouette_source
        self.mask_errors = mask_errors
        self.seed = seed
        self.frame_offset = frame_offset
        self.mask_targets = mask_targets
        self.photometric = photometric
        self.undistort = Undistorter(index.cameras)
        self.mask_sources = sorted({silhouette_source, mask_targets} - {None})  # the masks each view reads
        for source in self.mask_sources:
            missing = silhouette_path(index.root, index.layout, source, 0, self.frames[0])
            if not missing.is_file():
                raise DatasetError(missing, f"silhouettes '{source}' are missing; run `pvhdet silhouettes source={source}` first")

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, key: int | tuple[int, int]) -> Batch:
        """Sample ``key`` = index, or ``(index, epoch)`` as :class:`~pvhdet.data.sampling.EpochSampler`
        yields: the augmentation and mask-error randomness is a function of (seed, epoch, frame id)
        alone (the photometric one of (seed, epoch, frame id, view)), so a resumed or repeated run
        draws the same samples."""
        i, epoch = key if isinstance(key, tuple) else (key, 0)
        frame = self.frames[i]
        rng = np.random.default_rng([self.seed, epoch, self.frame_offset + frame])
        index, spec = self.index, self.targets
        ann = index.annotation(frame)
        calib_size = index.layout.calibration_size
        shift = self.augmentation.sample_shift(rng) if self.augmentation else NO_SHIFT
        views, sils, mask_targets, centers, feet = [], [], [], [], []
        for v, path in enumerate(index.image_paths[frame]):
            image = self.undistort.image(v, read_image(path, index.image_size))
            camera = index.cameras[v]
            calib_boxes = undistort_boxes(camera, ann.boxes[:, v])  # N x 4 undistorted calibration pixels
            tf = self.augmentation.sample(self.input_size, rng) if self.augmentation else identity_transform(self.input_size)
            view = network_view(image, shift.apply_camera(camera.undistorted()), tf)
            if self.photometric is not None:
                view = replace(view, image=self.photometric.apply(view.image, view.content, view_generator(self.seed, epoch, frame, v)))
            views.append(view)
            boxes = tf.apply_boxes(calib_boxes, calib_size)  # N x 4 network pixels, NaN = not visible
            img_t = encode_image_targets(boxes, self.input_size, spec.image_stride, spec.image_sigma)
            centers.append(img_t["target_img_center"])
            feet.append(img_t["target_img_foot"])
            masks = {source: self._mask(source, v, frame, image.shape[:2]) for source in self.mask_sources}  # H x W each
            if self.silhouette_source is not None:
                sils.append(self._silhouette(masks[self.silhouette_source], calib_boxes, tf, rng))
            if self.mask_targets is not None:
                clean = tf.apply_image(masks[self.mask_targets], interpolation=cv2.INTER_AREA)  # input H x W
                mask_targets.append(encode_silhouette_target(clean, spec.silhouette_stride))
        sample = {
            **stack_views(views),
            "target_img_center": torch.stack(centers),
            "target_img_foot": torch.stack(feet),
            "frame": torch.tensor(self.frame_offset + frame, dtype=torch.int64),
        }
        if sils:
            sample["silhouettes"] = torch.from_numpy(np.stack(sils))[:, None].float()
        if mask_targets:
            sample["target_img_silhouette"] = torch.stack(mask_targets)  # V x 1 x h x w
        xy = shift.apply_points(ann.xy)  # N x 2 metres in the (shifted) frame of the cameras
        inside = spec.bev.contains(xy)
        sample.update(encode_bev_targets(xy[inside], spec.bev, spec.bev_sigma_cells, spec.max_objects))
        world = np.zeros((spec.max_objects, 2), dtype=np.float32)
        mask = np.zeros(spec.max_objects, dtype=bool)
        world[: int(inside.sum())] = xy[inside]
        mask[: int(inside.sum())] = True
        sample["world_xy"] = torch.from_numpy(world)
        sample["world_mask"] = torch.from_numpy(mask)
        return sample

    def _mask(self, source: str, view: int, frame: int, stored_size: tuple[int, int]) -> np.ndarray:
        """The stored ``source`` mask of ``(view, frame)``, undistorted: float32 H x W in [0, 1]."""
        index = self.index
        return self.undistort.mask(view, read_mask(silhouette_path(index.root, index.layout, source, view, frame), stored_size))

    def _silhouette(self, mask: np.ndarray, calib_boxes: np.ndarray, tf: ViewTransform, rng: np.random.Generator) -> np.ndarray:
        """The view's stored mask (H x W float in [0, 1]) with the mask-error model applied, then transformed."""
        if self.mask_errors is not None:
            size = mask.shape
            mask = self.mask_errors(mask, scale_boxes(calib_boxes, self.index.layout.calibration_size, size), rng)
        return tf.apply_image(mask.astype(np.float32), interpolation=cv2.INTER_AREA)
