"""The epoch sampler's contract: the order is a function of (seed, epoch), resumes mid-epoch, and shares
every frame among DDP processes."""

from __future__ import annotations

import pytest

from pvhdet.data.sampling import EpochSampler


def test_sampler_order_is_a_function_of_seed_and_epoch():
    a, b = EpochSampler(10, 2, seed=1), EpochSampler(10, 2, seed=1)
    for epoch in range(3):
        a.set_epoch(epoch), b.set_epoch(epoch)
        items = list(a)
        assert items == list(b) and sorted(i for i, _ in items) == list(range(10))
        assert {e for _, e in items} == {epoch}
    a.set_epoch(0)
    first = [i for i, _ in a]
    a.set_epoch(1)
    assert first != [i for i, _ in a]
    assert first != [i for i, _ in EpochSampler(10, 2, seed=2)]


def test_sampler_resumes_mid_epoch_and_rolls_over_a_finished_one():
    full = EpochSampler(10, 3, seed=0)
    full.set_epoch(2)
    resumed = EpochSampler(10, 3, seed=0, resume=(2, 2))  # 2 batches of 3 trained in epoch 2
    assert list(resumed) == list(full)[6:]
    assert len(resumed) == 10  # Lightning counts the skipped batches as done
    resumed.set_epoch(3)
    full.set_epoch(3)
    assert list(resumed) == list(full)  # later epochs are whole
    finished = EpochSampler(10, 3, seed=0, resume=(2, 4))  # ceil(10 / 3) = 4 batches: epoch 2 is over
    assert list(finished) == list(full)


@pytest.mark.parametrize("n, world", [(7, 2), (10, 3), (1, 2)])
def test_sampler_shares_cover_every_frame_under_ddp(n, world):
    shares = [list(EpochSampler(n, 1, seed=0, num_replicas=world, rank=r)) for r in range(world)]
    assert len({len(s) for s in shares}) == 1  # equal lengths: no process waits for another
    seen = [i for s in shares for i, _ in s]
    assert set(seen) == set(range(n)) and len(seen) == -(-n // world) * world
