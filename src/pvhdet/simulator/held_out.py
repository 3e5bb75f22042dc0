"""A synthetic dataset and test scenes held out from it: the test split rendered as scenes of its own.

:class:`HeldOutScenes` is a data config's ``synth`` source: a :class:`~pvhdet.simulator.SyntheticDataset`
that writes, besides its dataset at ``root``, one test scene per seed of ``test_seeds`` at
``<root>_test_scenes/scene_<seed>``, rendered as the dataset is (rig, image scale, crowd size)
but from that scene seed, so with other walkers (appearance and paths), occluders and lighting,
none of which a model trained on ``root`` has seen, ``test_frames`` frames each. Its folders
(:meth:`parts`) are ``root`` then the scenes in seed order, so with ``data.split=folders`` and
``data.test_folders=[1, ..., K]`` the DataModule trains on ``root`` and tests on the scenes, and
frame ``f`` of scene ``k`` is test frame ``k * 100000 + f`` in every result file
(:mod:`pvhdet.data.folders`), which keeps a block of consecutive test frames within one scene.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from pvhdet.errors import ConfigError
from pvhdet.simulator.rigs import load_rig
from pvhdet.simulator.writer import SyntheticDataset


@dataclass(frozen=True)
class HeldOutScenes(SyntheticDataset):
    """:class:`SyntheticDataset` fields, plus the scene seeds and frames of the held-out test scenes."""

    test_seeds: tuple[int, ...] = ()
    test_frames: int = 40

    def __post_init__(self) -> None:
        super().__post_init__()
        seeds = list(self.test_seeds)
        if self.count is not None:
            raise ConfigError(
                "data.synth: test scenes are held out from one dataset; synth.count (several datasets) does not combine with test_seeds"
            )
        if not seeds or len(set(seeds)) != len(seeds) or any(int(s) != s or s < 0 for s in seeds):
            raise ConfigError(f"data.synth.test_seeds must be distinct non-negative scene seeds, got {seeds}")
        if self.seed in seeds:
            raise ConfigError(f"data.synth.test_seeds holds {self.seed}, the seed of the training data: a test scene must be one not trained on")
        if int(self.test_frames) != self.test_frames or self.test_frames < 1:
            raise ConfigError(f"data.synth.test_frames must be a positive integer, got {self.test_frames!r}")
        if self.rig == "random":
            raise ConfigError(
                "data.synth: rig=random draws its cameras from the seed, so its test scenes would be other rigs (a held-out rig is synth.count with data.split=folders)"
            )
        if load_rig(self.rig, self.ring_cameras, self.seed, self.random_area).annotated_people(self.num_people):
            raise ConfigError(
                f"data.synth: the {self.rig} rig's people are its real annotated ones, so its test scenes would repeat the training walkers' paths"
                " (give data.synth.num_people for simulated walkers)"
            )

    def parts(self, root: Path | str) -> list[tuple[Path, dict]]:
        """The dataset at ``root``, then each test scene, with the :func:`~pvhdet.simulator.synthesize` options that write it."""
        options = {k: v for k, v in asdict(self).items() if k not in ("count", "test_seeds", "test_frames")}
        scenes = Path(f"{root}_test_scenes")
        return [(Path(root), options)] + [
            (scenes / f"scene_{s}", options | {"seed": int(s), "frames": int(self.test_frames)}) for s in self.test_seeds
        ]
