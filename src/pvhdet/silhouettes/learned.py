"""Source ``learned``: person masks from a pvhdet checkpoint's own silhouette head, which needs no
outside weights (train one with ``pvhdet fit model.silhouette_head=true`` on synthetic data: its
targets are the simulator's exact rendered masks, ``data.mask_targets=rendered``).

Every view is read at the stored size and undistorted, as the dataset reader does, resized to the
checkpoint's input size (its ``data.input_size``) and run through the checkpoint's encoder and
silhouette head (:meth:`pvhdet.models.MultiviewDetector.segment`); the probabilities, upsampled
to the stored size, are put back into the raw pixels (:meth:`~pvhdet.data.undistort.Undistorter.distort`)
and thresholded: binary 0 / 255 masks, person where the probability is at least ``threshold``.
With ``norm_stats=frame`` the encoder's BatchNorms normalise each frame's views by their own
statistics (:mod:`pvhdet.models.frame_norm`), one forward pass per frame.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import torch

from pvhdet.data.augment import identity_transform
from pvhdet.data.dataset import network_view, stack_views
from pvhdet.data.formats import DatasetIndex
from pvhdet.data.images import read_image
from pvhdet.data.masks import mask_size
from pvhdet.data.undistort import Undistorter
from pvhdet.errors import CheckpointError, ConfigError, DatasetError, one_line
from pvhdet.geometry import VoxelGrid
from pvhdet.models import MultiviewDetector, build_detector
from pvhdet.models.frame_norm import wants_frame_statistics

NET_PREFIX = "net."  # the detector's keys in a checkpoint's state_dict (DetectorLitModule.net)


def load_segmenter(ckpt_path: str | Path | None) -> tuple[MultiviewDetector, tuple[int, int]]:
    """The detector of a ``pvhdet fit`` checkpoint, built from its stored hyper-parameters as
    :class:`~pvhdet.lit.module.DetectorLitModule` builds it (``net``, ``grid``; the Lightning
    module itself is a layer above this package), in eval mode, and its training input size
    (H, W). A ConfigError without a path; a CheckpointError naming the file when it is missing,
    not a pvhdet checkpoint, or has no silhouette head."""
    if ckpt_path is None:
        raise ConfigError("silhouettes source=learned needs options.ckpt_path=<a checkpoint trained with model.silhouette_head=true>")
    path = Path(ckpt_path)
    if not path.is_file():
        raise CheckpointError(path, "no such checkpoint file (options.ckpt_path)")
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=True)
        hparams = checkpoint["hyper_parameters"]
        net_options, grid, input_size = hparams["net"], hparams["grid"], tuple(hparams["data"]["input_size"])
    except Exception as exc:  # corrupt files raise nearly anything (see commands.build.load_checkpoint)
        raise CheckpointError(path, f"not a readable pvhdet checkpoint ({exc.__class__.__name__}: {one_line(str(exc))[:300]})") from None
    if not net_options.get("silhouette_head"):
        raise CheckpointError(
            path, "this checkpoint has no silhouette head; train one with `pvhdet fit model.silhouette_head=true` on data with rendered masks"
        )
    net = build_detector(grid=VoxelGrid.from_fields(grid), **net_options)
    state = {k.removeprefix(NET_PREFIX): v for k, v in checkpoint["state_dict"].items() if k.startswith(NET_PREFIX)}
    try:
        net.load_state_dict(state)
    except RuntimeError as exc:
        raise CheckpointError(path, f"its weights do not fit the detector its hyper-parameters describe ({one_line(str(exc))[:300]})") from None
    return net.eval(), input_size


def learned_masks(
    index: DatasetIndex,
    todo: Sequence[tuple[int, int]],
    ckpt_path: str | None = None,
    threshold: float = 0.5,
    device: str = "cpu",
    batch_size: int = 4,
    norm_stats: str = "running",
) -> Iterator[tuple[int, int, np.ndarray]]:
    """Source ``learned``: the binary masks of ``todo``, ``batch_size`` views per forward pass
    (``norm_stats=frame``: one frame's views per pass, normalised by their own statistics).
    The checkpoint and options are checked here, before any mask is produced."""
    if index.image_paths is None:
        raise DatasetError(index.root / "Image_subsets", "learned silhouettes need the camera images")
    if not 0.0 < threshold < 1.0:
        raise ConfigError(f"silhouettes source=learned: options.threshold must be strictly between 0 and 1, got {threshold}")
    frame_statistics = wants_frame_statistics(norm_stats, "silhouettes source=learned: options.norm_stats")
    net, input_size = load_segmenter(ckpt_path)
    net.use_frame_statistics(frame_statistics)
    return _masks(index, todo, net.to(device), input_size, threshold, batch_size)


def learned_probabilities(
    index: DatasetIndex, todo: Sequence[tuple[int, int]], net: MultiviewDetector, input_size: tuple[int, int], batch_size: int = 4
) -> Iterator[tuple[int, int, np.ndarray]]:
    """``(view, frame, p)`` for each of ``todo``: the person probabilities of ``net``'s silhouette
    head (:func:`load_segmenter`) as float H x W in the stored raw pixels (the module docstring's
    pipeline, before the threshold), ``batch_size`` views per forward pass; with the net's frame
    statistics on, the views of one frame per pass (in ``todo``'s order of frames)."""
    size = mask_size(index)
    undistort = Undistorter(index.cameras)
    tf = identity_transform(input_size)
    device = next(net.parameters()).device
    if net.frame_statistics:
        by_frame: dict[int, list[tuple[int, int]]] = {}
        for view, frame in todo:
            by_frame.setdefault(frame, []).append((view, frame))
        chunks = list(by_frame.values())
    else:
        chunks = [todo[start : start + batch_size] for start in range(0, len(todo), batch_size)]
    for chunk in chunks:
        views = [network_view(undistort.image(v, read_image(index.image_paths[f][v], size)), index.cameras[v].undistorted(), tf) for v, f in chunk]
        images = stack_views(views)["images"].to(device)  # N x 3 x H x W
        with torch.inference_mode():
            probabilities = net.segment(images, size)[:, 0].cpu().numpy()  # N x stored H x W
        for (view, frame), p in zip(chunk, probabilities):
            yield view, frame, undistort.distort(view, p)


def _masks(
    index: DatasetIndex, todo: Sequence[tuple[int, int]], net: MultiviewDetector, input_size: tuple[int, int], threshold: float, batch_size: int
) -> Iterator[tuple[int, int, np.ndarray]]:
    for view, frame, p in learned_probabilities(index, todo, net, input_size, batch_size):
        yield view, frame, np.where(p >= threshold, 255, 0).astype(np.uint8)
