"""What a synthetic dataset shows: the composition of a rig, its people and its static world.

Everything here is a pure function of ``(rig, seed, frames, num_people)``: the same arguments
build the same :class:`Scene` (:class:`~pvhdet.simulator.frames.FrameRenderer` then turns it
into pixels).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pvhdet.simulator.people import (
    Appearance,
    FramePeople,
    sample_appearance,
    simulate_walkers,
    snap_people,
    wildtrack_people,
    wildtrack_rows,
)
from pvhdet.simulator.rigs import Rig
from pvhdet.simulator.solids import Solid
from pvhdet.simulator.world import Lighting, backdrop, ground, place_occluders, sample_lighting


@dataclass(frozen=True)
class Scene:
    """Everything a synthetic dataset shows. ``people[k]`` is frame ``people[k].frame``."""

    rig: Rig
    seed: int
    people: list[FramePeople]
    appearance: Appearance
    solids: list[Solid]
    lighting: Lighting


def build_scene(rig: Rig, num_frames: int, seed: int, num_people: int | None = None, texel: float = 0.02) -> Scene:
    """The scene of ``rig``: real Wildtrack people or ``num_people`` simulated walkers, occluders,
    ground (paving ``texel`` metres per texel), backdrop and lighting, all from ``seed``."""
    if num_frames < 1:
        raise ValueError(f"frames must be >= 1, got {num_frames}")
    grid = rig.layout.grid
    if rig.default_people is None:  # the real annotated people (the packaged wildtrack rig)
        rows = wildtrack_rows()
        people = wildtrack_people(rows, grid, num_frames, seed)
        solids, _ = place_occluders(rig, grid.world_from_position_id(rows[:, 2]), seed)
        ids = np.unique(np.concatenate([p.person_id for p in people]))
        appearance = sample_appearance(ids, seed)
    else:
        P = rig.default_people if num_people is None else num_people
        if P < 1:
            raise ValueError(f"num_people must be >= 1, got {P}")
        solids, obstacles = place_occluders(rig, np.zeros((0, 2)), seed)
        appearance = sample_appearance(np.arange(P), seed)
        people = snap_people(grid, simulate_walkers(rig.area, obstacles, P, num_frames, seed))
    solids = ground(rig, seed, texel) + solids + backdrop(rig, seed)
    return Scene(rig, seed, people, appearance, solids, sample_lighting(seed))
