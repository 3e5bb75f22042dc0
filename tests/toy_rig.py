"""A toy dataset for the silhouette tests: two look-at cameras over a 10 m x 10 m area, a static textured background
per camera, and people drawn as coloured ellipses inscribed in their projected boxes (exact ground-truth masks).
Calibration is 240 x 320, images are stored at half that size, so every source has to scale the annotation boxes."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pvhdet.data.formats import FrameAnnotation, Layout, write_annotation, write_camera
from pvhdet.geometry import Camera, WorldGrid

CAL_SIZE = (240, 320)  # (H, W) the calibrations describe


IMG_SIZE = (120, 160)  # (H, W) the images are stored at


PERSON_HEIGHT = 1.8


LAYOUT = Layout(
    name="toy",
    camera_names=("CamA", "CamB"),
    image_dirs=("C1", "C2"),
    grid=WorldGrid(origin=(0.0, 0.0), cell=0.05, nx=200, ny=200),
    calibration_size=CAL_SIZE,
    unit="m",
    depth_sign=1,
    annotation_digits=8,
    image_digits=8,
    image_ext=".png",
)


SMALL_MASKRCNN = dict(min_size=96, max_size=128, rpn_post_nms_top_n_test=20, box_detections_per_img=4, box_score_thresh=0.0)


def toy_cameras():
    return [
        Camera.look_at("CamA", (5.0, -4.0, 5.0), (5.0, 5.0, 0.0), focal=260.0, size=CAL_SIZE),
        Camera.look_at("CamB", (-4.0, 5.0, 5.0), (5.0, 5.0, 0.0), focal=260.0, size=CAL_SIZE),
    ]


def person_box(camera, xy) -> np.ndarray:
    """Calibration-pixel box (xmin, ymin, xmax, ymax) of a 1.8 m person standing at ``xy``."""
    uv, _ = camera.project(np.array([[xy[0], xy[1], 0.0], [xy[0], xy[1], PERSON_HEIGHT]]))
    (u, v_foot), (_, v_head) = uv
    half_w = 0.2 * (v_foot - v_head)
    return np.array([u - half_w, v_head, u + half_w, v_foot])


def to_stored(p: np.ndarray) -> np.ndarray:
    """Calibration pixel coordinates -> stored-image pixel coordinates, u -> (u + 0.5) s - 0.5."""
    return (p + 0.5) * (IMG_SIZE[0] / CAL_SIZE[0]) - 0.5


def build_dataset(root: Path, frames: int, people: int, seed: int = 0, images: bool = True) -> dict:
    """Write a toy dataset at ``root``; returns ground-truth masks {(view, frame): bool H x W}."""
    rng = np.random.default_rng(seed)
    cams = toy_cameras()
    for cam in cams:
        write_camera(root, LAYOUT, cam)
    LAYOUT.to_yaml(root / "dataset.yaml")
    (root / "annotations_positions").mkdir(parents=True)
    backgrounds = []
    for _ in cams:  # smooth blobs plus fine texture, 40..210
        coarse = cv2.resize(rng.uniform(40, 210, (6, 8, 3)).astype(np.float32), IMG_SIZE[::-1], interpolation=cv2.INTER_CUBIC)
        backgrounds.append(np.clip(coarse + rng.normal(0, 12, (*IMG_SIZE, 3)), 0, 255).astype(np.float32))
    hues = rng.integers(0, 180, people)
    colours = [tuple(int(c) for c in cv2.cvtColor(np.uint8([[[h, 230, 230]]]), cv2.COLOR_HSV2BGR)[0, 0]) for h in hues]
    pos = rng.uniform(2.5, 7.5, (people, 2))
    vel = rng.normal(0, 1, (people, 2))
    vel *= 0.3 / np.linalg.norm(vel, axis=1, keepdims=True)
    gt = {}
    for f in range(frames):
        pos += vel
        vel[(pos < 2.0) | (pos > 8.0)] *= -1
        pid = LAYOUT.grid.position_id_from_world(pos)
        xy = LAYOUT.grid.world_from_position_id(pid)
        boxes = np.stack([[person_box(cam, p) for cam in cams] for p in xy])  # N x V x 4
        ann = FrameAnnotation(frame=f, person_id=np.arange(people), position_id=pid, xy=xy, boxes=boxes)
        write_annotation(root / "annotations_positions" / LAYOUT.annotation_name(f), ann)
        for v, cam in enumerate(cams):
            image = backgrounds[v] + rng.normal(0, 2.0, (*IMG_SIZE, 3))
            mask = np.zeros(IMG_SIZE, np.uint8)
            shade = np.zeros(IMG_SIZE, np.uint8)
            for x0, _, x1, y1 in to_stored(boxes[:, v]):  # cast shadows on the ground, not people
                w = x1 - x0
                cv2.ellipse(shade, (int(round(x1 + 0.5 * w)), int(round(y1))), (int(round(w)), int(round(max(3, 0.4 * w)))), 0, 0, 360, 255, -1)
            image[shade > 0] *= 0.6
            depth = [cam.project(np.array([[*p, 0.0]]))[1][0] for p in xy]
            for n in np.argsort(depth)[::-1]:  # far to near
                x0, y0, x1, y1 = to_stored(boxes[n, v])
                centre = (int(round((x0 + x1) / 2)), int(round((y0 + y1) / 2)))
                axes = (int(round((x1 - x0) / 2)), int(round((y1 - y0) / 2)))
                cv2.ellipse(image, centre, axes, 0, 0, 360, colours[n], -1)
                cv2.ellipse(mask, centre, axes, 0, 0, 360, 255, -1)
            gt[(v, f)] = mask > 0
            if images:
                folder = root / "Image_subsets" / LAYOUT.image_dirs[v]
                folder.mkdir(parents=True, exist_ok=True)
                cv2.imwrite(str(folder / LAYOUT.image_name(f)), np.clip(image, 0, 255).astype(np.uint8))
    return gt


def png_files(root: Path, source: str) -> list[Path]:
    return sorted((root / "silhouettes" / source).rglob("*.png"))
