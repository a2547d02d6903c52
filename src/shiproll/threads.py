"""Compiled kernels run over blocks of a batch on several threads.

The batched kernels are plain serial loops compiled with ``nogil=True``; this module calls one on
disjoint blocks of rows (or chunks) from a few Python threads, which then run in parallel. A numba
``parallel=True`` kernel would do the same but compiles its loop body a second time for numba's
thread pool, several seconds per kernel on every fresh installation (the compiled code is cached
on disk after the first run). The threads take the next block as they finish one, so that blocks
of unequal cost (points of a map that stop early) keep every thread busy. Results do not depend on
the number of threads: each block's arithmetic is its own.
"""

import itertools
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba

__all__ = ["on_threads", "thread_count"]


def thread_count(parallel: bool = True) -> int:
    """Threads to use: numba's thread count (``NUMBA_NUM_THREADS``, the cores by default), or 1."""
    return numba.get_num_threads() if parallel else 1


def on_threads(run: Callable[[int, int], None], n: int, block: int, threads: int | None = None) -> None:
    """``run(start, stop)`` over ``0 .. n`` in blocks of ``block`` (the last one shorter), on
    ``threads`` threads (default :func:`thread_count`); on this thread alone where there is one
    block or one thread. ``run`` must write only its own block's results; an exception in it is
    raised here."""
    blocks = -(-n // block)
    threads = min(thread_count() if threads is None else threads, blocks)
    if threads <= 1:
        if n > 0:
            run(0, n)
        return
    following = itertools.count()  # next() on it is atomic under the GIL: each block is taken once

    def worker():
        for b in following:
            if b >= blocks:
                return
            run(b * block, min(n, (b + 1) * block))

    with ThreadPoolExecutor(threads) as pool:
        for future in [pool.submit(worker) for _ in range(threads)]:
            future.result()
