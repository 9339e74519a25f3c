"""Where the chunks of a Monte-Carlo study run: in this process (the default; imports no Dask)
or on a Dask cluster (``dask.distributed``): a ``LocalCluster`` started on this machine
(``local``) or an existing scheduler (``tcp://host:8786``).

Both give the same numbers bit for bit: a chunk's result depends only on the study and its
robot indices (:mod:`fuzzydsl.experiments.batch_run`). An engine's ``map`` yields chunk results
as they complete (in any order: the caller places them by ``start``), so the caller holds only
per-robot scalars, never the traces.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from fuzzydsl.errors import FzError, Span
from fuzzydsl.experiments.batch_run import ChunkResult, Study, run_chunk

Progress = Callable[[int], None]


class InProcess:
    """Run the chunks one after the other here."""

    name = "in-process"
    workers = 1

    def map(self, study: Study, chunks: Sequence[tuple[int, int]],
            progress: Progress | None = None) -> Iterator[ChunkResult]:
        """Each chunk's result, in order."""
        for start, stop in chunks:
            yield run_chunk(study, start, stop, progress=progress)

    def run_one(self, study: Study, start: int, stop: int, trace: int) -> ChunkResult:
        """One chunk with the time series of robot ``trace``."""
        return run_chunk(study, start, stop, trace=trace)

    def close(self) -> None:
        """Nothing to release."""


#: Every thread pool of a worker process limited to one thread: a worker runs one chunk at a
#: time on one core, and BLAS or numba threads of its own would fight the other workers.
ONE_THREAD = {name: "1" for name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS",
                                     "OPENBLAS_NUM_THREADS", "NUMEXPR_NUM_THREADS",
                                     "NUMBA_NUM_THREADS", "VECLIB_MAXIMUM_THREADS")}
#: Configuration of the LocalCluster's processes. A chunk holds the GIL for minutes, and each
#: wake-up of a worker's housekeeping threads takes it from the chunk: the statistical
#: profiler (every 10 ms by default), the event-loop health tick (20 ms), the memory monitor
#: (100 ms) and the system monitor (500 ms). The profiler is off and the rest run a few
#: times a second at most (measured: ~12 % of a worker's CPU time with the defaults).
LOCAL_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.tick.limit": "60s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def _warm_up() -> None:
    """Import what a chunk needs once, while the cluster starts (not in the first chunk)."""
    import fuzzydsl.control.flc  # noqa: F401
    import fuzzydsl.control.pcc  # noqa: F401
    import fuzzydsl.experiments.path_following  # noqa: F401
    import fuzzydsl.sim  # noqa: F401


class DaskEngine:
    """Submit the chunks to a Dask cluster: ``address`` ``local`` starts a ``LocalCluster`` of
    ``workers`` single-threaded processes (default: one per core), anything else is the
    address of a running scheduler (its workers need fuzzydsl installed, same version)."""

    def __init__(self, address: str, workers: int | None = None) -> None:
        try:
            import dask
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise FzError("--dask needs dask.distributed, which is not installed", Span("--dask"),
                          hint="pip install 'fuzzydsl[dask]' (or 'dask[distributed]')") from None
        self._cluster = None
        if address == "local":
            n = workers or os.cpu_count() or 1
            environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
            # Dask's default 64 KiB malloc trim threshold hands a chunk's per-step arrays back
            # to the OS after every step, to fault them in again on the next (measured: 6x
            # the page faults of the same chunk in process, ~9 % of its CPU time)
            environ.pop("MALLOC_TRIM_THRESHOLD_", None)
            with dask.config.set({**LOCAL_CONFIG,
                                  "distributed.nanny.pre-spawn-environ": environ | ONE_THREAD}):
                # ":0": no fixed HTTP port, so no "port 8787 in use" warning beside another
                # cluster (without bokeh there is no dashboard on it anyway)
                self._cluster = LocalCluster(n_workers=n, threads_per_worker=1,
                                             processes=True, dashboard_address=":0",
                                             silence_logs=logging.ERROR)
            self.client = Client(self._cluster)
            self.client.run(_warm_up)
            self.name = f"dask LocalCluster ({n} workers)"
        else:
            if "://" not in address:
                raise FzError(f"bad Dask address '{address}'", Span("--dask"),
                              hint="use 'local' or a scheduler address like tcp://host:8786")
            try:
                self.client = Client(address, timeout="10s")
            except (OSError, TimeoutError) as err:
                raise FzError(f"cannot reach the Dask scheduler at {address}: {err}",
                              Span("--dask")) from None
            self.name = f"dask {address}"
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def map(self, study: Study, chunks: Sequence[tuple[int, int]],
            progress: Progress | None = None) -> Iterator[ChunkResult]:
        """Each chunk's result as it completes."""
        from dask.distributed import as_completed

        shared = self.client.scatter(study, broadcast=True)
        futures = [self.client.submit(run_chunk, shared, a, b, pure=False) for a, b in chunks]
        for fut in as_completed(futures):
            res: ChunkResult = fut.result()
            fut.release()
            if progress is not None:
                progress(res.steps * len(res.rmse_mm))
            yield res

    def run_one(self, study: Study, start: int, stop: int, trace: int) -> ChunkResult:
        """One chunk with the time series of robot ``trace``, on the cluster."""
        return self.client.submit(run_chunk, study, start, stop, trace, pure=False).result()

    def close(self) -> None:
        """Disconnect (and stop the LocalCluster this engine started)."""
        self.client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_engine(dask: str | None, workers: int | None = None) -> Any:
    """``InProcess()`` without ``dask``, else a :class:`DaskEngine`."""
    return InProcess() if not dask else DaskEngine(dask, workers)
