"""What a Dask worker runs for one tile (imported by name on the worker: it needs krit only)."""

from __future__ import annotations

import os
import time


def run_tile(problem, ref, rows, threads: int):
    """``(arrays, meta)``: ``problem.compute(funcs, rows)`` with the model of ``ref`` (built once
    per worker process) over ``threads`` numba threads; ``meta`` = (pid, CPU seconds of the
    process during the tile, wall seconds, nodes)."""
    import numba

    from . import model_of

    funcs = model_of(ref).funcs
    numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    c0, w0 = time.process_time(), time.perf_counter()
    out = problem.compute(funcs, rows)
    return out, (os.getpid(), time.process_time() - c0, time.perf_counter() - w0, len(rows))
