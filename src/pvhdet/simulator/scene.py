"""What a synthetic dataset shows: the composition of a rig, its people and its static world.

Everything here is a pure function of ``(rig, seed, frames, num_people, randomize)``: the same
arguments build the same :class:`Scene` (:class:`~pvhdet.simulator.frames.FrameRenderer` then
turns it into pixels).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pvhdet.simulator.body import seat_height
from pvhdet.simulator.people import (
    Appearance,
    FramePeople,
    join_stationary,
    place_stationary,
    sample_appearance,
    simulate_walkers,
    snap_people,
    snap_to_grid,
    wildtrack_people,
    wildtrack_rows,
)
from pvhdet.simulator.randomization import NO_RANDOMIZATION, DomainRandomization, stream
from pvhdet.simulator.rigs import Rig
from pvhdet.simulator.solids import Solid
from pvhdet.simulator.world import Lighting, backdrop, ground, place_occluders, random_buildings, sample_lighting, seat


@dataclass(frozen=True)
class Scene:
    """Everything a synthetic dataset shows. ``people[k]`` is frame ``people[k].frame``."""

    rig: Rig
    seed: int
    people: list[FramePeople]
    appearance: Appearance
    solids: list[Solid]
    lighting: Lighting
    randomize: DomainRandomization = NO_RANDOMIZATION


def build_scene(
    rig: Rig, num_frames: int, seed: int, num_people: int | None = None, texel: float = 0.02, randomize: DomainRandomization = NO_RANDOMIZATION
) -> Scene:
    """The scene of ``rig``: real Wildtrack people (``num_people`` None on the packaged wildtrack
    rig) or ``num_people`` simulated walkers (default the rig's ``default_people``), occluders,
    ground (paving ``texel`` metres per texel), backdrop and lighting, all from ``seed``, widened
    by the switches of ``randomize`` (``people_postures`` applies to the simulated rigs: some of
    their ``num_people`` stand still or sit on benches)."""
    if num_frames < 1:
        raise ValueError(f"frames must be >= 1, got {num_frames}")
    grid = rig.layout.grid
    if rig.annotated_people(num_people):
        rows = wildtrack_rows()
        people = wildtrack_people(rows, grid, num_frames, seed)
        solids, _ = place_occluders(rig, grid.world_from_position_id(rows[:, 2]), seed, randomize.scene_objects)
        ids = np.unique(np.concatenate([p.person_id for p in people]))
        appearance = sample_appearance(ids, seed, randomize)
    else:
        P = rig.default_people if num_people is None else num_people
        if P < 1:
            raise ValueError(f"num_people must be >= 1, got {P}")
        solids, obstacles = place_occluders(rig, np.zeros((0, 2)), seed, randomize.scene_objects)
        appearance = sample_appearance(np.arange(P), seed, randomize)
        if randomize.people_postures and P > 1:
            still = place_stationary(rig.area, obstacles, P, seed)
            still = replace(still, xy=snap_to_grid(grid, still.xy))
            walkers = P - len(still.xy)
            for n in np.flatnonzero(still.sitting):
                row = walkers + n
                top = seat_height(appearance.height[row], appearance.build[row])
                solids += seat(still.xy[n], still.yaw[n], top, stream(seed, "people_postures", row))
            walk = snap_people(grid, simulate_walkers(rig.area, obstacles + still.obstacles(), walkers, num_frames, seed))
            people = join_stationary(walk, still)
        else:
            people = snap_people(grid, simulate_walkers(rig.area, obstacles, P, num_frames, seed))
    buildings = random_buildings(rig, seed, randomize.scene_textures) if randomize.scene_buildings else backdrop(rig, seed, randomize.scene_textures)
    solids = ground(rig, seed, texel, randomize.scene_textures) + solids + buildings
    return Scene(rig, seed, people, appearance, solids, sample_lighting(seed, randomize), randomize)
