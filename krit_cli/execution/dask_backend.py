"""The ``dask`` backend: tiles on a Dask distributed cluster (``pip install 'krit[cluster]'``).

:class:`DaskExecutor` connects a ``distributed.Client`` to the scheduler at ``address``,
sends the run's problem to every worker once (``Client.scatter(broadcast=True)``), submits one
task per tile (:func:`.worker.run_tile`) and hands each finished tile to ``on_done`` in the
calling thread as it arrives. Nothing waits without a bound: connecting waits at most
``connect_timeout`` seconds (also for a first worker), and when no tile finishes for
``tile_timeout`` seconds, or the scheduler is lost, or a tile fails (an exception on the
worker, or ``KilledWorker`` after Dask's allowed retries on other workers), the run stops with
:class:`ClusterFailure` (exit status 1); the tiles finished before were already passed to
``on_done`` (and kept on disk by the runner's tile store: krit run --resume).
"""

from __future__ import annotations

import time
import uuid

from . import ClusterFailure


def _import_distributed():
    try:
        import distributed
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ClusterFailure("execution.backend 'dask' needs the 'distributed' package: "
                             "pip install 'krit[cluster]'") from exc
    return distributed


class DaskExecutor:
    """``executor(problem, todo, on_done)`` on the cluster at ``address`` (module docstring).
    ``worker_threads``: numba threads per tile on a worker (run one Dask worker thread per core
    with 1, or one Dask thread per worker with more). ``stats``: per computed tile
    (worker pid, CPU s, wall s, nodes)."""

    backend = "dask"

    def __init__(self, address: str, ref, *, worker_threads: int = 1, connect_timeout: float = 30.0,
                 tile_timeout: float = 600.0, poll: float = 0.1):
        self.address = address
        self.ref = ref
        self.worker_threads = int(worker_threads)
        self.connect_timeout = float(connect_timeout)
        self.tile_timeout = float(tile_timeout)
        self.poll = float(poll)
        self.client = None
        self.stats: list = []

    def __enter__(self):
        distributed = _import_distributed()
        try:
            self.client = distributed.Client(self.address, timeout=self.connect_timeout, set_as_default=False)
            self.client.wait_for_workers(1, timeout=self.connect_timeout)
        except Exception as exc:
            self.close()
            raise ClusterFailure(f"cannot use the Dask scheduler at {self.address}: {type(exc).__name__}: {exc} "
                                 f"(waited at most {self.connect_timeout:g} s for it and a worker)") from None
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self) -> None:
        if self.client is not None:
            try:
                self.client.close(timeout=min(self.connect_timeout, 10.0))
            except Exception:
                pass
            self.client = None

    def __call__(self, problem, todo, on_done) -> None:
        if not todo:
            return
        if self.client is None:
            raise RuntimeError("DaskExecutor used outside its 'with' block")
        from .worker import run_tile

        client = self.client
        tag = uuid.uuid4().hex[:12]
        futures = {}
        try:
            try:
                pf = client.scatter(problem, broadcast=True, hash=False, timeout=self.connect_timeout)
                rf = client.scatter(self.ref, broadcast=True, hash=False, timeout=self.connect_timeout)
                for key, rows in todo:
                    f = client.submit(run_tile, pf, rf, rows, self.worker_threads, key=f"krit-{tag}-{key}",
                                      pure=False, retries=0)
                    futures[f] = key
            except Exception as exc:
                raise ClusterFailure(f"Dask scheduler at {self.address}: submitting the tiles failed: "
                                     f"{type(exc).__name__}: {exc}") from None
            pending = set(futures)
            last = ok = time.monotonic()
            while pending:
                try:
                    if not any(f.done() for f in pending):
                        time.sleep(self.poll)
                    done = {f for f in pending if f.done()}
                    pending -= done
                except Exception as exc:
                    raise ClusterFailure(f"lost the Dask scheduler at {self.address}: {type(exc).__name__}: "
                                         f"{exc}") from None
                for f in done:
                    self._finish(f, futures[f], on_done)
                now = time.monotonic()
                if client.status == "running":
                    ok = now
                if done:
                    last = now
                elif client.status not in ("running", "connecting", "newly-created") or now - ok > self.connect_timeout:
                    raise ClusterFailure(f"lost the Dask scheduler at {self.address} (client {client.status}); "
                                         f"{len(pending)} of {len(futures)} tile(s) not finished")
                elif now - last > self.tile_timeout:
                    raise ClusterFailure(f"no tile finished on the Dask cluster at {self.address} for "
                                         f"{self.tile_timeout:g} s (execution.tile_timeout); {len(pending)} of "
                                         f"{len(futures)} tile(s) not finished (workers lost?)")
        finally:
            left = [f for f in futures if not f.done()]
            if left:
                try:
                    client.cancel(left)
                except Exception:
                    pass

    def _finish(self, f, key, on_done) -> None:
        if f.status != "finished":
            try:
                exc = f.exception(timeout=self.connect_timeout)
            except Exception as e:  # cancelled, or the scheduler went away
                exc = e
            raise ClusterFailure(f"tile {key} failed on the Dask cluster ({f.status}): {type(exc).__name__}: {exc}")
        try:
            res, meta = f.result(timeout=self.connect_timeout)
        except Exception as exc:
            raise ClusterFailure(f"tile {key}: fetching its result failed: {type(exc).__name__}: {exc}") from None
        self.stats.append(meta)
        on_done(key, res)
