"""An mp4 of the ground plane: the BEV occupancy heatmap per frame (world x right, y up, as the
figures of :mod:`pvhdet.viz.bev`) with the detections (white rings) and confirmed tracks (a colour per id, its id and its last positions), optionally beside
the camera views with the same points projected onto their ground. Drawn with OpenCV, written
frame by frame (nothing kept in memory)."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import cv2
import numpy as np

from pvhdet.geometry import Camera, WorldGrid

TRAIL = 10  # positions of a track's trail


def track_colour(track_id: int) -> tuple[int, int, int]:
    """A stable, saturated BGR colour per track id (golden-angle hues)."""
    hue = int((track_id * 137.508) % 180)
    bgr = cv2.cvtColor(np.uint8([[[hue, 220, 255]]]), cv2.COLOR_HSV2BGR)[0, 0]
    return int(bgr[0]), int(bgr[1]), int(bgr[2])


class BevVideo:
    """``write(heat, detections, tracks[, images])`` appends one frame to the mp4 at ``path``.

    ``heat``: Y x X occupancy probabilities in [0, 1] on ``bev``; ``detections``: N x 2 world
    metres; ``tracks``: ``{track id: (x, y) metres}`` of this frame; ``images``: the frame's BGR
    camera images (only with ``cameras``, the rig's cameras at any image size of their aspect),
    tiled beside the map with the points projected onto the ground (z = 0). ``height`` is the
    output height in pixels."""

    def __init__(self, path: Path | str, bev: WorldGrid, fps: float, cameras: list[Camera] | None = None, height: int = 540) -> None:
        self.path, self.bev, self.cameras = Path(path), bev, cameras
        self.scale = height / bev.ny  # output pixels per BEV cell
        self.map_size = (height, int(round(bev.nx * self.scale)))
        self.tile_size = (height // 2, int(round(height // 2 * cameras[0].image_size[1] / cameras[0].image_size[0]))) if cameras else None
        cols = (len(cameras) + 1) // 2 if cameras else 0
        width = self.map_size[1] + cols * (self.tile_size[1] if cameras else 0)
        width += width % 2  # codecs want even sizes
        self.size = (height + height % 2, width)
        self.writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*"mp4v"), float(fps), (self.size[1], self.size[0]))
        if not self.writer.isOpened():
            raise OSError(f"{self.path}: OpenCV cannot write an mp4 here")
        self.trails: dict[int, deque] = {}

    def _map_px(self, xy: np.ndarray) -> np.ndarray:
        """World metres N x 2 -> integer pixels N x 2 of the map image (world y up, as the figures)."""
        uv = (self.bev.cell_from_world(xy) + 0.5) * self.scale - 0.5
        uv[:, 1] = self.map_size[0] - 1 - uv[:, 1]
        return np.rint(uv).astype(np.int32).reshape(-1, 2)

    def _map(self, heat: np.ndarray, detections: np.ndarray, tracks: dict[int, tuple[float, float]]) -> np.ndarray:
        image = cv2.applyColorMap(np.uint8(np.clip(heat, 0, 1) * 255), cv2.COLORMAP_VIRIDIS)
        image = np.ascontiguousarray(cv2.resize(image, (self.map_size[1], self.map_size[0]), interpolation=cv2.INTER_NEAREST)[::-1])
        radius = max(3, int(round(0.3 / self.bev.cell * self.scale)))  # a 30 cm ring
        for u, v in self._map_px(detections):
            cv2.circle(image, (int(u), int(v)), radius, (255, 255, 255), 1, cv2.LINE_AA)
        for track_id, xy in tracks.items():
            trail = self.trails.setdefault(track_id, deque(maxlen=TRAIL))
            trail.append(xy)
            colour = track_colour(track_id)
            px = self._map_px(np.array(trail))
            cv2.polylines(image, [px.reshape(-1, 1, 2)], False, colour, 1, cv2.LINE_AA)
            cv2.circle(image, tuple(int(c) for c in px[-1]), radius, colour, -1, cv2.LINE_AA)
            cv2.putText(image, str(track_id), (int(px[-1, 0]) + radius, int(px[-1, 1])), cv2.FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv2.LINE_AA)
        return image

    def _view(self, image: np.ndarray, camera: Camera, detections: np.ndarray, tracks: dict[int, tuple[float, float]]) -> np.ndarray:
        th, tw = self.tile_size
        tile = cv2.resize(image, (tw, th), interpolation=cv2.INTER_AREA)
        cam = camera.resized(th, tw)
        points = [(p, (255, 255, 255), 3) for p in detections] + [(np.asarray(p), track_colour(i), 5) for i, p in tracks.items()]
        for xy, colour, r in points:
            uv, depth = cam.project(np.array([[xy[0], xy[1], 0.0]]))
            if depth[0] > 0 and 0 <= uv[0, 0] < tw and 0 <= uv[0, 1] < th:
                cv2.circle(tile, (int(uv[0, 0]), int(uv[0, 1])), r, colour, 2 if r == 3 else -1, cv2.LINE_AA)
        cv2.putText(tile, camera.name, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1, cv2.LINE_AA)
        return tile

    def write(self, heat: np.ndarray, detections: np.ndarray, tracks: dict[int, tuple[float, float]], images: list[np.ndarray] | None = None) -> None:
        canvas = np.zeros((*self.size, 3), np.uint8)
        canvas[: self.map_size[0], : self.map_size[1]] = self._map(heat, detections, tracks)
        if self.cameras and images is not None:
            th, tw = self.tile_size
            for v, (image, camera) in enumerate(zip(images, self.cameras)):
                y, x = (v % 2) * th, self.map_size[1] + (v // 2) * tw
                canvas[y : y + th, x : x + tw] = self._view(image, camera, detections, tracks)
        self.writer.write(canvas)

    def close(self) -> None:
        self.writer.release()
