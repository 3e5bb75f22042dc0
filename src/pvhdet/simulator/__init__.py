"""Synthetic multi-view pedestrian datasets rendered on real camera rigs, written in the public Wildtrack / MultiviewX layout.

:func:`synthesize` renders a dataset on a real rig (``wildtrack``: the real calibrations and
the real annotated positions; ``multiviewx``: the real calibrations and simulated walkers) or
on a generic ``ring`` of cameras, with images, rendered silhouettes and annotations that the
dataset loaders (``pvhdet.data.formats.load_index``) read like the real data.

- What the dataset shows (:func:`build_scene`, a pure function of rig, seed, frames, people and
  domain randomization): :mod:`.rigs` (cameras), :mod:`.people` (appearance, positions, motion),
  :mod:`.world` (occluders, ground, backdrop, lighting; built from :mod:`.solids` and
  :mod:`.textures`), composed in :mod:`.scene`; :mod:`.randomization`
  (:class:`DomainRandomization`) says which components vary beyond the base renderer.
- How it is drawn, with OpenCV: :mod:`.static` (the static layer, once per camera),
  :mod:`.body` (the body model and its posing), :mod:`.views` (people in one view, with the
  clothing patterns of :mod:`.patterns`), :mod:`.sensor` (each camera's optics, exposure,
  noise and compression), :mod:`.frames` (every view of a frame, :class:`FrameRenderer`);
  :mod:`.raster` holds the conventions the layers share.
- How it is stored: :mod:`.writer` (atomic files, resume, one writer per folder, process pool);
  :class:`SyntheticDataset` is what a data config's ``synth`` node builds, the DataModule's data
  source (``pvhdet synth`` is :mod:`pvhdet.commands.synth`).
"""

from pvhdet.simulator.frames import FrameRenderer
from pvhdet.simulator.randomization import DomainRandomization
from pvhdet.simulator.rigs import RIGS, Rig, load_rig
from pvhdet.simulator.scene import Scene, build_scene
from pvhdet.simulator.writer import SyntheticDataset, ground_texel, image_size_for, synthesize, wait_for_synthesis

__all__ = [
    "RIGS",
    "DomainRandomization",
    "FrameRenderer",
    "Rig",
    "Scene",
    "SyntheticDataset",
    "build_scene",
    "ground_texel",
    "image_size_for",
    "load_rig",
    "synthesize",
    "wait_for_synthesis",
]
