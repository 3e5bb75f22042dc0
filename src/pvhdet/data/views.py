"""A subset of a rig's cameras as a dataset of its own (``data.views``): the same frames and the
same people, seen by fewer cameras.

The ground truth is unchanged: every annotated person of a frame, whether or not one of the kept
cameras sees them, as with the whole rig (a person no camera sees stays a person to detect). Each
person's boxes, the images, silhouettes and calibrations are those of the kept cameras, in the
order given.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from pvhdet.data.formats import DatasetIndex, FrameAnnotation, Layout, read_annotation
from pvhdet.errors import ConfigError


@dataclass
class ViewSubset(DatasetIndex):
    """A :class:`DatasetIndex` of the cameras ``views`` of a rig laid out as ``full_layout``."""

    full_layout: Layout | None = None
    views: tuple[int, ...] = ()

    def annotation(self, frame: int) -> FrameAnnotation:
        """The frame's annotation (read against the whole rig) with the kept cameras' boxes, N x V' x 4."""
        if frame not in self._annotations:
            whole = read_annotation(self.annotation_paths[frame], self.full_layout, frame)
            boxes = whole.boxes[:, list(self.views)]
            boxes.setflags(write=False)
            self._annotations[frame] = replace(whole, boxes=boxes)
        return self._annotations[frame]


def select_views(index: DatasetIndex, views: Sequence[int]) -> ViewSubset:
    """``index`` seen by its cameras ``views`` (0-based, in the rig's camera order, each once);
    ConfigError naming ``data.views`` for an empty list, a repeat or a camera the rig lacks."""
    views = list(views)
    V = index.num_views
    if not views or len(set(views)) != len(views) or any(int(v) != v or not 0 <= v < V for v in views):
        raise ConfigError(f"data.views must list distinct cameras 0..{V - 1} of the {V}-camera rig at {index.root}, got {views}")
    views = [int(v) for v in views]
    layout = replace(
        index.layout, camera_names=tuple(index.layout.camera_names[v] for v in views), image_dirs=tuple(index.layout.image_dirs[v] for v in views)
    )
    image_paths = None if index.image_paths is None else {f: [paths[v] for v in views] for f, paths in index.image_paths.items()}
    return ViewSubset(
        root=index.root,
        layout=layout,
        cameras=[index.cameras[v] for v in views],
        frames=index.frames,
        annotation_paths=index.annotation_paths,
        image_paths=image_paths,
        image_size=index.image_size,
        problems=index.problems,
        full_layout=index.layout,
        views=tuple(views),
    )
