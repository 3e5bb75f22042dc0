"""LightningDataModule over one dataset on disk, or several alike: index, splits, loaders.

``root`` is one dataset folder, or a list of folders (e.g. synthetic data rendered on several
rigs); a ``synth`` source with ``count`` renders several under ``root`` (``rig_000``, ...). Several
folders must share the positionID grid and camera count, and their frames are numbered apart
(:mod:`pvhdet.data.folders`: frame ``f`` of folder ``k`` is ``k * 100000 + f``); with one folder
everything below is as for one dataset.

Splits (``split``):

- ``holdout`` (the community's protocol): the first ``train_fraction`` of the annotated frames (in
  frame order, in each folder) are for training, the rest for testing. ``val_fraction`` of the
  training part (its last frames) is held out for validation and checkpoint selection; with
  ``val_fraction=0`` (the paper's recipe: all 360 training frames are trained on) there is no
  validation at all, and the last checkpoint is the one tested. Nothing is ever selected on the
  test frames.
- ``all``: every frame is the test split (score a model on a whole other dataset); not for fit.
- ``folders``: every frame of the folders ``test_folders`` (indices, negative from the end) is a
  test frame, the other folders' frames train (``val_fraction`` of each, its last, validate): a
  held-out rig.

``predict`` always runs on every frame, whatever the split.

``views`` keeps a subset of the rig's cameras in every folder (:mod:`pvhdet.data.views`).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import lightning as L
from torch.utils.data import DataLoader

from pvhdet.data.augment import Augmentation
from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.folders import ConcatFrames, check_alike
from pvhdet.data.formats import DatasetIndex, Layout, load_index, resolve_layout
from pvhdet.data.mask_errors import MaskErrorModel
from pvhdet.data.masks import check_threshold, silhouette_path
from pvhdet.data.photometric import Photometric
from pvhdet.data.sampling import EpochSampler, ResumableLoader
from pvhdet.data.views import select_views
from pvhdet.errors import ConfigError
from pvhdet.frame_ids import MAX_FOLDERS, frame_id, split_frame_id
from pvhdet.geometry import WorldGrid

log = logging.getLogger(__name__)


SPLITS = ("holdout", "all", "folders")


def split_validation(frames: list[int], val_fraction: float) -> tuple[list[int], list[int]]:
    """(train, val) from frame-ordered ``frames``: the last ``val_fraction`` (at least one frame
    when it is > 0) validate; val is empty when val_fraction=0."""
    if not 0 <= val_fraction < 1:
        raise ConfigError(f"val_fraction must be in [0, 1), got {val_fraction}")
    n_val = int(round(len(frames) * val_fraction))
    if val_fraction > 0 and n_val < 1:
        n_val = 1
    return frames[: len(frames) - n_val], frames[len(frames) - n_val :]


def split_frames(frames: list[int], train_fraction: float, val_fraction: float) -> tuple[list[int], list[int], list[int]]:
    """(train, val, test) frame lists from frame-ordered ``frames``; val is empty when val_fraction=0."""
    if not 0 < train_fraction < 1 or not 0 <= val_fraction < 1:
        raise ConfigError(f"train_fraction must be in (0, 1) and val_fraction in [0, 1), got {train_fraction}, {val_fraction}")
    frames = sorted(frames)
    n_train = int(round(len(frames) * train_fraction))
    if n_train < 1 or n_train >= len(frames):
        raise ConfigError(f"{len(frames)} frames cannot be split {train_fraction:.0%} / {1 - train_fraction:.0%}")
    train, val = split_validation(frames[:n_train], val_fraction)
    return train, val, frames[n_train:]


def held_out_folders(test_folders: list[int], count: int) -> list[int]:
    """``test_folders`` (indices into ``count`` folders, negative from the end) as sorted indices;
    ConfigError unless they name existing folders and leave at least one to train on."""
    if count < 2:
        raise ConfigError(f"data.split=folders holds out whole folders: data.root names {count} folder(s), it needs at least 2")
    if not test_folders or any(not isinstance(k, int) or not -count <= k < count for k in test_folders):
        raise ConfigError(f"data.test_folders must be indices of the {count} data folders (-{count} .. {count - 1}), got {list(test_folders)}")
    held = sorted({k % count for k in test_folders})
    if len(held) == count:
        raise ConfigError(f"data.test_folders {list(test_folders)} holds out every one of the {count} folders: none is left to train on")
    return held


@dataclass(frozen=True)
class ServedModel:
    """What the data serves a built detector (:meth:`MultiviewDataModule.serve`): image targets drawn
    at ``image_stride`` (its encoder's), the silhouette source loaded as its occupancy's input
    (None: it builds no occupancy volume, so none is read), and the source whose masks are its
    silhouette head's targets (None: it has no such head), drawn at ``silhouette_stride`` (its
    head's grid)."""

    image_stride: int
    silhouettes: str | None
    mask_targets: str | None = None
    silhouette_stride: int = 4


class DataSource(Protocol):
    """What puts a dataset on disk before it is read (e.g. :class:`pvhdet.simulator.SyntheticDataset`,
    built from a data config's ``synth`` node)."""

    def folders(self, root: Path) -> list[Path]:
        """The dataset folders it writes at ``root`` (``[root]``, or several under it)."""

    def write(self, root: Path) -> object:
        """Write (or complete) the dataset(s) at ``root``."""

    def wait(self, root: Path) -> object:
        """Wait, writing nothing, until another process has written them."""


class MultiviewDataModule(L.LightningDataModule):
    """Train/val/test/predict loaders over the dataset at ``root`` (format wildtrack|multiviewx|generic),
    or the datasets in the folders of a list ``root`` (module docstring)."""

    def __init__(
        self,
        root: str | list[str],
        format: str = "generic",
        num_views: int | None = None,
        input_size: tuple[int, int] = (720, 1280),
        bev_cell: float = 0.1,
        train_fraction: float = 0.9,
        val_fraction: float = 0.1,
        split: str = "holdout",
        test_folders: tuple[int, ...] = (-1,),
        max_frames: int | None = None,
        batch_size: int = 1,
        num_workers: int = 0,
        scale_range: tuple[float, float] = (0.8, 1.2),
        world_shift_cells: float = 0.0,
        augment: bool = True,
        silhouettes: str | None = None,
        mask_errors: str | dict | None = None,
        mask_targets: str | None = "rendered",
        photometric: bool | str | dict | None = None,
        bev_sigma_cells: float = 1.0,
        image_sigma: float = 1.0,
        max_objects: int = 128,
        seed: int = 0,
        synth: DataSource | None = None,
        views: list[int] | None = None,
    ) -> None:
        super().__init__()
        several = not isinstance(root, (str, Path))
        if several and synth is not None:
            raise ConfigError("data.synth renders one data.root (several with synth.count); a list data.root names folders already written")
        self.root = None if several else Path(root)  # one folder, or where synth writes its folders
        self.folders = [Path(r) for r in root] if several else synth.folders(self.root) if synth is not None else [self.root]
        if not 1 <= len(self.folders) <= MAX_FOLDERS:
            raise ConfigError(f"data.root must name 1 to {MAX_FOLDERS} dataset folders, got {len(self.folders)}")
        self.format = format
        self.num_views = num_views
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.bev_cell = bev_cell
        if split not in SPLITS:
            raise ConfigError(f"data.split must be one of {', '.join(SPLITS)}, got {split!r}")
        self.split = split
        self.test_folders = held_out_folders(list(test_folders), len(self.folders)) if split == "folders" else []
        self.train_fraction, self.val_fraction = train_fraction, val_fraction
        self.max_frames = max_frames
        self.batch_size, self.num_workers = batch_size, num_workers
        self.scale_range, self.world_shift_cells, self.augment = tuple(scale_range), world_shift_cells, augment
        self.silhouettes = silhouettes
        self.mask_errors = mask_errors
        self.mask_targets = mask_targets
        self.photometric = Photometric.from_config(photometric)  # refused here when malformed
        self.bev_sigma_cells, self.image_sigma, self.max_objects = bev_sigma_cells, image_sigma, max_objects
        self.seed = seed
        self.synth = synth
        self.views = views
        self.served: ServedModel | None = None  # what the built model needs: serve(net), before setup()
        self._indexes: list[DatasetIndex] | None = None
        self.datasets: dict[str, MultiviewFrames | ConcatFrames] = {}

    # --- geometry the model needs before it is built -------------------------------------------
    def indexes(self) -> list[DatasetIndex]:
        """Index every folder (once; idempotent); raises DatasetError on structural problems (and
        on folders that differ in grid or camera count, :func:`~pvhdet.data.folders.check_alike`)
        and logs the others (unpaired frames, people off the BEV grid)."""
        if self._indexes is None:
            indexes = [load_index(f, resolve_layout(f, self.format), num_views=self.num_views) for f in self.folders]
            indexes = indexes if self.views is None else [select_views(index, self.views) for index in indexes]
            check_alike(indexes)
            self._indexes = indexes
            for index in indexes:
                for problem in index.problems:
                    log.warning("%s: %s", index.root, problem)
                self.warn_people_outside(index, index.frames)
        return self._indexes

    def load(self) -> DatasetIndex:
        """The index of the dataset (see :meth:`indexes`) where the data is one folder; ConfigError
        where it is several (what needs one dataset's frame numbers, e.g. tracking, takes one)."""
        indexes = self.indexes()
        if len(indexes) > 1:
            raise ConfigError(f"the data is {len(indexes)} dataset folders ({indexes[0].root}, ...): this needs one, give data.root=<one folder>")
        return indexes[0]

    @property
    def index(self) -> DatasetIndex:
        """The dataset's index (:meth:`load`)."""
        return self.load()

    @property
    def layout(self) -> Layout:
        """The first folder's layout; every folder has its grid and camera count."""
        return self.indexes()[0].layout

    @property
    def bev_grid(self) -> WorldGrid:
        return self.layout.grid.with_cell(self.bev_cell)

    @property
    def position_grid(self) -> WorldGrid:
        return self.layout.grid

    # --- Lightning hooks ---------------------------------------------------------------------
    def prepare_data(self) -> None:
        """Have the data source (``synth``) write the dataset(s) at ``root`` (a synthetic one is
        rendered, or a partial one resumed; of several, the missing ones). Only one process per
        node does this (see :meth:`wait_for_data`)."""
        if self.synth is not None:
            self.synth.write(self.root)

    def wait_for_data(self) -> None:
        """What the other processes do instead of :meth:`prepare_data`: wait, writing nothing,
        until the writing process has completed the dataset."""
        if self.synth is not None:
            self.synth.wait(self.root)

    def serve(self, net) -> ServedModel:
        """Wire the built detector ``net`` to this data, once, before :meth:`setup`: image targets
        at its image stride, silhouettes only when it builds an occupancy volume (a baseline loads
        none), the stored silhouettes' recorded threshold checked against the one its
        occupancy binarises them at (refused where they differ), and the ``mask_targets`` masks
        when it has a silhouette head (whatever its occupancy; fit needs them, the other stages
        read them where the dataset has them). The configured options are left as they are;
        what is served is :attr:`served`."""
        source = self.silhouettes if net.needs_silhouettes else None
        if self.silhouettes and source is None:
            log.info("the model builds no occupancy volume: not loading silhouettes '%s'", self.silhouettes)
        for folder in self.folders if source is not None else ():
            check_threshold(folder, source, net.mask_threshold)
        if net.has_silhouette_head and not self.mask_targets:
            raise ConfigError("model.silhouette_head=true needs data.mask_targets=<silhouette source> (rendered: the simulator's exact masks)")
        targets = self.mask_targets if net.has_silhouette_head else None
        self.served = ServedModel(net.image_stride, source, targets, net.silhouette_stride)
        return self.served

    @property
    def has_validation(self) -> bool:
        """Whether fit validates (and selects checkpoints) on a held-out part of the training frames."""
        return self.split in ("holdout", "folders") and self.val_fraction > 0

    def augmentation(self) -> Augmentation | None:
        """The training augmentation; the world shift is stated in cells of the positionID grid."""
        if not self.augment:
            return None
        return Augmentation(self.scale_range, world_shift_m=self.world_shift_cells * self.position_grid.cell)

    def folder_frames(self) -> list[list[int]]:
        """Every usable frame of each folder, as frame ids (the first ``max_frames`` of each when set)."""
        frames = [index.frames[: self.max_frames] if self.max_frames else index.frames for index in self.indexes()]
        return [[frame_id(k, f) for f in fs] for k, fs in enumerate(frames)]

    def frames(self) -> list[int]:
        """Every usable frame id (one folder: its frame numbers)."""
        return [f for fs in self.folder_frames() for f in fs]

    def splits(self) -> dict[str, list[int]]:
        """Frame ids of each split this DataModule serves (``predict``: every frame)."""
        frames = self.frames()
        if self.split == "all":
            return {"test": frames, "predict": frames}
        parts = {"train": [], "val": [], "test": []}
        for k, fs in enumerate(self.folder_frames()):
            if self.split == "folders":
                train, val, test = ([], [], fs) if k in self.test_folders else (*split_validation(fs, self.val_fraction), [])
            else:
                train, val, test = split_frames(fs, self.train_fraction, self.val_fraction)
            for name, ids in zip(parts, (train, val, test)):
                parts[name] += ids
        return {**parts, "predict": frames}

    def setup(self, stage: str | None = None) -> None:
        indexes = self.indexes()
        if stage == "fit" and self.split == "all":
            raise ConfigError("data.split=all makes every frame a test frame; fit needs data.split=holdout")
        if self.served is None:
            raise ConfigError("MultiviewDataModule.setup() needs the model wired first: call serve(net) with the built detector")
        served = self.served
        spec = TargetSpec(self.bev_grid, self.bev_sigma_cells, served.image_stride, self.image_sigma, self.max_objects, served.silhouette_stride)
        mask_errors = [self.mask_error_model(index) for index in indexes]
        augmentation = self.augmentation()
        splits = {"predict": self.frames()} if stage == "predict" else self.splits()
        mask_targets = [self.mask_targets_of(index, stage) for index in indexes]
        self.datasets = {}
        for name, ids in splits.items():
            frames = [[] for _ in indexes]  # each folder's frame numbers, in the order of ids
            for folder, frame in (split_frame_id(i, len(indexes)) for i in ids):
                frames[folder].append(frame)
            parts = [
                MultiviewFrames(
                    index,
                    fs,
                    self.input_size,
                    spec,
                    augmentation=augmentation if name == "train" else None,
                    silhouette_source=self.served.silhouettes,
                    mask_errors=errors,
                    seed=self.seed,
                    frame_offset=frame_id(k, 0),
                    mask_targets=targets,
                    photometric=self.photometric if name == "train" else None,
                )
                for k, (index, fs, errors, targets) in enumerate(zip(indexes, frames, mask_errors, mask_targets))
                if fs
            ]
            if parts:
                self.datasets[name] = parts[0] if len(indexes) == 1 else ConcatFrames(parts)

    def mask_targets_of(self, index: DatasetIndex, stage: str | None) -> str | None:
        """The silhouette head's mask targets read from one folder: the served source, or None
        outside fit where the folder has none of those masks (a test on real frames: the head is
        not scored there; fit needs them, and the dataset refuses to train without them)."""
        source = self.served.mask_targets
        if source and stage != "fit" and not silhouette_path(index.root, index.layout, source, 0, index.frames[0]).is_file():
            log.info("no '%s' masks in %s: the silhouette head is not scored (only fit needs them)", source, index.root)
            return None
        return source

    def warn_people_outside(self, index: DatasetIndex, frames: list[int]) -> int:
        """Log how many annotated people of ``frames`` (of ``index``) lie outside the BEV grid
        (they are neither training targets nor ground truth); returns that number."""
        grid = self.bev_grid
        people = [index.annotation(f).xy for f in frames]
        outside = sum(int((~grid.contains(xy)).sum()) for xy in people)
        if outside:
            log.warning(
                "%s: %d of %d annotated people lie outside the BEV grid %s and are ignored (targets and ground truth)",
                index.root,
                outside,
                sum(len(xy) for xy in people),
                grid.extent,
            )
        return outside

    def mask_error_model(self, index: DatasetIndex):
        """The configured silhouette error model for the folder of ``index`` (a preset name or
        MaskErrorModel fields), or None.

        Preset pixel sizes are stated for 1080-row images and scaled to the stored mask height."""
        if not self.mask_errors or self.served is None or self.served.silhouettes is None:
            return None
        if isinstance(self.mask_errors, str):
            height = index.image_size[0] if index.image_size else index.layout.calibration_size[0]
            return MaskErrorModel.preset(self.mask_errors, image_height=height, seed=self.seed)
        return MaskErrorModel(**self.mask_errors)

    def _loader(self, split: str, sampler: EpochSampler | None = None) -> DataLoader:
        loader = DataLoader if sampler is None else ResumableLoader
        return loader(
            self.datasets[split],
            batch_size=self.batch_size,
            sampler=sampler,
            num_workers=self.num_workers,
            persistent_workers=self.num_workers > 0,
        )

    def train_dataloader(self) -> DataLoader:
        """Shuffled per (seed, epoch) and resumed where the trainer's restored loop counters say
        (see :mod:`pvhdet.data.sampling`): a killed run continues with the frames it had not seen."""
        trainer = self.trainer
        world, rank, resume = 1, 0, (0, 0)
        if trainer is not None:
            world, rank = trainer.world_size, trainer.global_rank
            resume = (trainer.current_epoch, trainer.fit_loop.epoch_loop.batch_progress.current.processed)
        sampler = EpochSampler(len(self.datasets["train"]), self.batch_size, self.seed, num_replicas=world, rank=rank, resume=resume)
        return self._loader("train", sampler)

    def val_dataloader(self) -> DataLoader | list:
        return self._loader("val") if "val" in self.datasets else []  # []: Lightning skips validation

    def test_dataloader(self) -> DataLoader:
        return self._loader("test")

    def predict_dataloader(self) -> DataLoader:
        return self._loader("predict")
