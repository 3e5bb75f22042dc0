"""Training order that survives being killed: a pure function of (seed, epoch), resumable mid-epoch.

:class:`EpochSampler` shuffles ``n`` training frames with a generator seeded by ``(seed, epoch)``
alone, so a resumed run sees exactly the order an uninterrupted run sees. Each item it yields is
``(index, epoch)``: the dataset keys its augmentation randomness on them (not on torch's global
RNG, whose state a checkpoint does not hold), so the samples are identical too.

Resuming: Lightning restores its loop counters (epoch, batches trained) before it asks the
DataModule for the training loader; the DataModule passes them to the sampler as ``resume``,
and the sampler skips those frames of that epoch only. The sampler is a
``DistributedSampler`` (one disjoint share per process, padded by repeats like Lightning's own),
so Lightning leaves it alone under DDP. :class:`ResumableLoader` saves the sampling contract in
each checkpoint and refuses a resume that would draw a different order.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import torch
from torch.utils.data import DataLoader, DistributedSampler

from pvhdet.errors import ConfigError


class EpochSampler(DistributedSampler):
    """Indices of ``n`` frames as ``(index, epoch)``, shuffled per ``(seed, epoch)``.

    ``resume=(epoch, batches_done)``: the epoch in progress and how many of this process's
    batches of ``batch_size`` in it were already trained; those are skipped, later epochs start
    at 0, and a finished epoch continues at the start of the next one. ``len()`` stays the full
    epoch (Lightning counts the skipped batches as done).
    """

    def __init__(
        self,
        n: int,
        batch_size: int,
        seed: int = 0,
        shuffle: bool = True,
        num_replicas: int = 1,
        rank: int = 0,
        resume: tuple[int, int] = (0, 0),
    ) -> None:
        super().__init__(range(n), num_replicas=num_replicas, rank=rank, shuffle=shuffle, seed=seed, drop_last=False)
        self.n, self.batch_size = n, batch_size
        epoch, done = resume
        if done >= math.ceil(self.num_samples / batch_size):
            epoch, done = epoch + 1, 0
        self.start_epoch, self.start_batch = epoch, done
        self.epoch = epoch  # Lightning calls set_epoch only after it has made the first iterator

    def order(self, epoch: int) -> list[int]:
        """This process's share of epoch ``epoch``: every ``num_replicas``-th of the padded order."""
        if self.shuffle:
            g = torch.Generator().manual_seed(self.seed * 1_000_003 + epoch)
            order = torch.randperm(self.n, generator=g).tolist()
        else:
            order = list(range(self.n))
        padded = (order * math.ceil(self.total_size / self.n))[: self.total_size]  # total_size: n rounded up to the world
        return padded[self.rank : self.total_size : self.num_replicas]

    def __iter__(self) -> Iterator[tuple[int, int]]:
        skip = self.start_batch * self.batch_size if self.epoch == self.start_epoch else 0
        return iter([(i, self.epoch) for i in self.order(self.epoch)[skip:]])

    def contract(self) -> dict[str, int]:
        """What fixes the order: frames, batch size, seed, processes (a resume must match it)."""
        return {"frames": self.n, "batch_size": self.batch_size, "seed": self.seed, "processes": self.num_replicas}


class ResumableLoader(DataLoader):
    """A DataLoader over an :class:`EpochSampler` that Lightning treats as resumable: its state is
    the sampler's contract, stored in every checkpoint; resuming with another one (a different
    split, batch size, seed or number of processes) raises instead of training on another order.
    Where to continue comes from the trainer's own counters (see the module docstring)."""

    sampler: EpochSampler

    def state_dict(self) -> dict[str, int]:
        return self.sampler.contract()

    def load_state_dict(self, state: dict[str, int]) -> None:
        if state != self.sampler.contract():
            raise ConfigError(f"cannot resume: the checkpoint was trained with {state}, this run samples {self.sampler.contract()}")
