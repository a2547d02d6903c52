"""Blocks of a batch on threads (shiproll.threads): every index once, any thread count, errors raised."""

import threading

import numpy as np
import pytest

from shiproll.threads import on_threads


@pytest.mark.parametrize("n, block, threads", [(0, 4, 2), (1, 4, 2), (10, 3, 2), (10, 3, 1), (64, 64, 4), (65, 8, 3)])
def test_every_index_runs_once_in_blocks_of_the_size(n, block, threads):
    hits = np.zeros(n, dtype=int)
    spans = []

    def run(a, b):
        spans.append((a, b))
        hits[a:b] += 1

    on_threads(run, n, block, threads)
    assert (hits == 1).all()
    if threads > 1:  # on one thread the whole range is one call
        assert all(b - a == block for a, b in spans if b < n)


def test_blocks_run_on_several_threads():
    seen = set()
    barrier = threading.Barrier(2, timeout=10)

    def run(a, b):
        seen.add(threading.get_ident())
        if a < 2:
            barrier.wait()  # the first two blocks wait for each other: two threads must run at once

    on_threads(run, 8, 1, 2)
    assert len(seen) == 2


def test_an_error_in_a_block_is_raised():
    def run(a, b):
        if a <= 5 < b:
            raise ValueError("block 5")

    with pytest.raises(ValueError, match="block 5"):
        on_threads(run, 10, 1, 2)
