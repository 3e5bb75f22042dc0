"""``pvhdet data-check``: validate a dataset before anyone trains on it.

Reads every calibration, every annotation file and every image header, then measures, per
camera, how well the annotated ground points agree with the boxes: the distance in pixels
between the projection of each annotated position (z=0) and the bottom centre of its box. A unit
or axis mix-up shows as errors of hundreds of pixels; a sound dataset has medians of a few
pixels (real Wildtrack: 3-16 px). Boxes are drawn on the stored (raw) images: for a camera with
lens distortion their feet are undistorted before the comparison, and the report gives each
camera's distortion coefficients and the largest shift undistortion makes in its image.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pvhdet.data.formats import IMAGE_EXTENSIONS, DatasetIndex, Layout, check_image_size, image_size_of, load_index
from pvhdet.data.undistort import max_displacement, undistort_boxes


@dataclass(frozen=True)
class CameraCheck:
    name: str
    people: int  # visible annotated boxes over all frames
    median_px: float
    p90_px: float
    outside_share: float  # share of visible boxes whose projected ground point is outside the image
    distortion: tuple[float, ...]  # OpenCV coefficients (k1, k2, p1, p2, k3, ...) of the stored images
    max_shift_px: float  # largest displacement undistortion makes, calibration pixels (0: none)

    def distortion_text(self) -> str:
        if not any(self.distortion):
            return "none"
        return f"{' '.join(f'{d:+.4g}' for d in self.distortion)} (up to {self.max_shift_px:.0f} px)"


@dataclass(frozen=True)
class CheckReport:
    index: DatasetIndex
    cameras: list[CameraCheck]
    frames: int
    people: int
    images_checked: int

    def table(self) -> str:
        """Plain-text report, one row per camera."""
        lay = self.index.layout
        lines = [
            f"dataset {self.index.root} ({lay.name}): {len(self.index.cameras)} cameras, {self.frames} annotated frames, "
            f"{self.people} people, {self.images_checked} image headers checked",
            f"{'camera':<10} {'people':>7} {'median px':>10} {'p90 px':>8} {'outside':>8}  distortion (k1 k2 p1 p2 k3 ...)",
        ]
        for c in self.cameras:
            lines.append(f"{c.name:<10} {c.people:>7d} {c.median_px:>10.1f} {c.p90_px:>8.1f} {c.outside_share:>7.1%}  {c.distortion_text()}")
        lines += [f"note: {p}" for p in self.index.problems]
        return "\n".join(lines)


def check_dataset(root, layout: Layout, num_views: int | None = None) -> CheckReport:
    """Index ``root`` checking all image headers, parse all annotations, measure reprojection."""
    index = load_index(root, layout, num_views=num_views, check_all_images=True)
    errors: list[list[float]] = [[] for _ in index.cameras]
    outside = np.zeros(len(index.cameras))
    people = 0
    frames = sorted(index.annotation_paths)
    for frame in frames:
        ann = index.annotation(frame)
        people += len(ann)
        ground = np.concatenate([ann.xy, np.zeros((len(ann), 1))], axis=1)
        for v, cam in enumerate(index.cameras):
            seen = ~np.isnan(ann.boxes[:, v, 0])
            if not seen.any():
                continue
            uv, _ = cam.project(ground[seen])
            box = undistort_boxes(cam, ann.boxes[seen, v])  # N x 4 undistorted pixels
            foot = np.stack([(box[:, 0] + box[:, 2]) / 2, box[:, 3]], axis=1)
            errors[v].extend(np.linalg.norm(uv - foot, axis=1).tolist())
            H, W = cam.image_size
            out = (uv[:, 0] < 0) | (uv[:, 0] >= W) | (uv[:, 1] < 0) | (uv[:, 1] >= H)
            outside[v] += out.sum()
    images_checked = 0
    if index.image_paths is not None:  # images of unannotated frames are checked too
        for folder in (index.root / "Image_subsets" / d for d in index.layout.image_dirs):
            for p in sorted(folder.iterdir()):
                if p.suffix.lower() in IMAGE_EXTENSIONS:
                    check_image_size(p, image_size_of(p), index.layout.calibration_size)
                    images_checked += 1
    cams = [
        CameraCheck(
            name=cam.name,
            people=len(e),
            median_px=float(np.median(e)) if e else float("nan"),
            p90_px=float(np.percentile(e, 90)) if e else float("nan"),
            outside_share=float(outside[v] / len(e)) if e else 0.0,
            distortion=tuple(float(d) for d in cam.dist),
            max_shift_px=max_displacement(cam),
        )
        for v, (cam, e) in enumerate(zip(index.cameras, errors))
    ]
    return CheckReport(index=index, cameras=cams, frames=len(frames), people=people, images_checked=images_checked)
