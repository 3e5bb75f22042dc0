"""Domain randomization: which parts of the synthetic world vary beyond the base renderer.

A detector trained only on synthetic renders transfers to realistic pixels when the renders
vary widely in everything the detector should ignore (clothing, scenery, light, camera). Each
switch of :class:`DomainRandomization` widens one component; with every switch off the renderer
draws exactly (bit for bit) what it drew before randomization existed, so datasets rendered
without randomization keep their bytes and their ``synth.json``.

Every component draws from its own random stream of the scene seed (:func:`stream`), so turning
one component off (an ablation) leaves what the others draw unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields

import numpy as np

from pvhdet.errors import ConfigError


@dataclass(frozen=True)
class DomainRandomization:
    """Per-component switches (all off: the base renderer). The ranges each switch opens are the
    named constants of the module that draws it."""

    # people (people.py, body.py, patterns.py)
    people_shape: bool = False  # heights 1.1..2.05 m (some children), builds 0.8..1.3
    people_colours: bool = False  # continuous skin tones, dyed and grey hair, bald heads, any clothing colour
    people_patterns: bool = False  # stripes, pinstripes, checks, dots, colour blocks and denim noise on clothes
    people_accessories: bool = False  # handbags, shoulder bags; backpacks and hats more often
    people_gait: bool = False  # per-person walk-cycle phase, stride length and arm swing
    people_postures: bool = False  # people standing still and people sitting on benches (simulated rigs)
    # scene (world.py, textures.py)
    scene_textures: bool = False  # ground (cobbles, slabs, bricks, concrete, asphalt; far grass) and facade variety
    scene_objects: bool = False  # more distractors: street lamps, trees in the area, signs, parked cars, parasols, columns
    scene_buildings: bool = False  # nearer, taller, varied buildings (houses with gables, towers) casting large shadows
    # light (world.py, static.py, views.py)
    light_sun: bool = False  # sun 15..75 degrees high, warm sun and bluish sky light
    light_sky: bool = False  # sky colour and gradient: deep blue to overcast grey
    light_shadows: bool = False  # shadow darkness; people and objects in cast shadows are lit by the sky only
    light_exposure: bool = False  # per-camera exposure and gamma
    # camera (sensor.py; images only, silhouettes and annotations stay exact)
    camera_noise: bool = False  # sensor noise
    camera_blur: bool = False  # defocus and motion blur
    camera_jpeg: bool = False  # JPEG compression artefacts
    camera_white_balance: bool = False  # per-camera colour gains
    camera_vignetting: bool = False  # darker image corners

    @classmethod
    def preset(cls, name: str) -> DomainRandomization:
        """``none`` (every switch off) or ``full`` (every switch on)."""
        if name not in PRESETS:
            raise ConfigError(f"randomize: unknown preset {name!r}; use one of {', '.join(PRESETS)} or a mapping of switches")
        return cls(**dict.fromkeys(SWITCHES, PRESETS[name]))

    @classmethod
    def of(cls, value: DomainRandomization | Mapping | str | None) -> DomainRandomization:
        """The randomization ``value`` names: an instance, a preset name, a mapping of switches
        (optionally with ``preset`` for the unnamed ones; ``_target_`` is ignored) or None (none)."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, str):
            return cls.preset(value)
        if not isinstance(value, Mapping):
            raise ConfigError(f"randomize must be none, full or a mapping of switches, got {value!r}")
        options = {k: v for k, v in value.items() if k != "_target_"}
        base = cls.preset(options.pop("preset", "none"))
        unknown = sorted(set(options) - set(SWITCHES))
        if unknown:
            raise ConfigError(f"randomize: unknown switch(es) {', '.join(unknown)}; the switches are {', '.join(SWITCHES)}")
        bad = sorted(k for k, v in options.items() if not isinstance(v, (bool, np.bool_)))
        if bad:
            raise ConfigError(f"randomize: {', '.join(f'{k}={options[k]!r}' for k in bad)}: switches are true or false")
        return cls(**{**asdict(base), **{k: bool(v) for k, v in options.items()}})

    @property
    def any(self) -> bool:
        return any(asdict(self).values())

    def to_dict(self) -> dict[str, bool]:
        return asdict(self)


SWITCHES = tuple(f.name for f in fields(DomainRandomization))
PRESETS = {"none": False, "full": True}
NO_RANDOMIZATION = DomainRandomization()

# The random stream of each component: numpy seed sequence [scene seed, STREAM[switch], ...].
# The base renderer uses streams 1..11; these never collide with them.
STREAM = {name: 20 + i for i, name in enumerate(SWITCHES)}


def stream(seed: int, switch: str, *keys: int) -> np.random.Generator:
    """The random generator of component ``switch`` for scene ``seed`` (and ``keys``, e.g. a person id)."""
    return np.random.default_rng([int(seed), STREAM[switch], *map(int, keys)])
