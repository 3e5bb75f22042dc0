"""Synthetic multi-view pedestrian datasets in the public Wildtrack / MultiviewX on-disk layout.

:func:`synthesize` renders a dataset on a real rig (``wildtrack``: the real calibrations and
the real annotated positions; ``multiviewx``: the real calibrations and simulated walkers) or
on a generic ``ring`` of cameras, with images, rendered silhouettes and annotations that the
dataset loaders (``pvhdet.data.formats.load_index``) read like the real data.

- :mod:`.scene`: rigs, people (appearance, positions, motion), static world, lighting.
- :mod:`.render`: the OpenCV renderer (static layer per camera, people per frame).
- :mod:`.writer`: the on-disk writer (atomic files, resume, process pool).
"""

from pvhdet.data.synthetic.scene import RIGS, Scene, build_scene, load_rig
from pvhdet.data.synthetic.writer import synthesize, wait_for_synthesis

__all__ = ["RIGS", "Scene", "build_scene", "load_rig", "synthesize", "wait_for_synthesis"]
