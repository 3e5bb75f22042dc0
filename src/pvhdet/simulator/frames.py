"""A scene's frames as pixels: every view's image and mask, and the frame's annotation.

:class:`FrameRenderer` renders each camera's static layer once, then per frame poses the
people, draws them in every view, develops each view through its camera's
:class:`~pvhdet.simulator.sensor.Sensor` (the frame's exposure, and the camera effects of domain
randomization) and keeps the boxes of the people visible enough in each view.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pvhdet.data.formats import FrameAnnotation
from pvhdet.geometry import WorldGrid
from pvhdet.simulator.body import part_table, pose_bodies
from pvhdet.simulator.scene import Scene
from pvhdet.simulator.sensor import sample_sensor
from pvhdet.simulator.solids import ShadowCasters
from pvhdet.simulator.static import render_static
from pvhdet.simulator.views import amodal_boxes, render_view

MIN_VISIBLE_FULLRES_PIXELS = 20  # fewer visible pixels (at calibration size) = not visible in that view
SUNLIT_HEIGHTS = (0.3, 0.6, 0.9)  # light_shadows: a person is sunlit by the share of these points (times the height) the sun reaches


@dataclass(frozen=True)
class RenderedFrame:
    """One frame of every view, and its annotation (boxes at calibration size)."""

    images: list[np.ndarray]  # V x (H x W x 3 uint8 BGR)
    masks: list[np.ndarray]  # V x (H x W uint8)
    annotation: FrameAnnotation


class FrameRenderer:
    """Renders the frames of a scene at ``image_size``; holds the per-camera static layers.

    Picklable and free of the scene's textures, so a process pool can hold one per worker.
    """

    def __init__(self, scene: Scene, image_size: tuple[int, int], supersample: int = 2) -> None:
        self.seed = scene.seed
        self.people = scene.people
        self.appearance = scene.appearance
        self.lighting = scene.lighting
        self.grid: WorldGrid = scene.rig.layout.grid
        self.cameras = list(scene.rig.cameras)
        self.draw_cameras = [c.resized(*image_size) for c in self.cameras]
        self.image_size = image_size
        self.table = part_table(scene.appearance)
        self.casters = ShadowCasters.of(scene.solids) if scene.randomize.light_shadows else None
        self.statics = [render_static(scene.solids, c, scene.lighting, supersample, self.casters) for c in self.draw_cameras]
        H, W = image_size
        Hc, Wc = self.cameras[0].image_size
        self.min_pixels = max(1, math.ceil(MIN_VISIBLE_FULLRES_PIXELS * H * W / (Hc * Wc)))
        rng = np.random.default_rng([scene.seed, 10])
        exposure = rng.uniform(0.94, 1.06, len(self.cameras))
        self.sensors = [sample_sensor(scene.seed, v, float(e), image_size, scene.randomize) for v, e in enumerate(exposure)]

    @property
    def frames(self) -> list[int]:
        return [p.frame for p in self.people]

    def render(self, k: int) -> RenderedFrame:
        """Frame ``self.people[k]``: images, masks and its annotation (boxes at calibration size)."""
        people = self.people[k]
        body = pose_bodies(people, self.appearance)
        rng = np.random.default_rng([self.seed, 9, people.frame])
        gain = rng.uniform(0.88, 1.1)
        tint = rng.uniform(0.97, 1.03, 3)
        V, N = len(self.cameras), len(people)
        boxes = np.full((N, V, 4), np.nan)
        images, masks = [], []
        sunlit = self._sunlit(people.xy, body.rows)
        for v, (cam, draw, static, sensor) in enumerate(zip(self.cameras, self.draw_cameras, self.statics, self.sensors)):
            out = render_view(body, self.table, draw, static, self.lighting, sunlit)
            g = gain * sensor.exposure * rng.uniform(0.98, 1.02) * tint  # per channel (B, G, R)
            images.append(sensor.develop(out.image, g, people.frame))
            masks.append(out.mask)
            amodal, front = amodal_boxes(body, self.table, cam)
            seen = front & (out.visible_pixels >= self.min_pixels)
            boxes[seen, v] = amodal[seen]
        ids = self.grid.position_id_from_world(people.xy)
        xy = self.grid.world_from_position_id(ids).reshape(N, 2)
        annotation = FrameAnnotation(people.frame, people.person_id.copy(), ids, xy, boxes)
        return RenderedFrame(images, masks, annotation)

    def _sunlit(self, xy: np.ndarray, rows: np.ndarray) -> np.ndarray | float:
        """The share of each person (at ``xy``, N x 2; appearance ``rows``) the sun reaches (N;
        1.0 for all without ``light_shadows``): points above ``xy`` at ``SUNLIT_HEIGHTS`` of the
        person's height, tested against the shadow casters."""
        if self.casters is None:
            return 1.0
        z = self.appearance.height[rows][:, None] * np.array(SUNLIT_HEIGHTS)  # N x K
        points = np.concatenate([np.repeat(xy[:, None], z.shape[1], 1), z[..., None]], -1)  # N x K x 3
        return self.casters.sunlit(points.reshape(-1, 3), self.lighting.sun).reshape(z.shape).mean(1)
