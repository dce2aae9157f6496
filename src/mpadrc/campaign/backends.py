"""Where runs execute: in this process, on a local process pool, or on a Dask distributed cluster.

Every backend runs the same pure function
(:func:`mpadrc.campaign.execute.run_one`) on the same plain inputs and yields
the records as they finish, keeping at most ``window`` runs in flight (so a
stop or an interruption loses at most those).  Order of completion does not
matter: the campaign sorts by run index.

* :class:`InlineBackend` -- this process, one run after another.
* :class:`LocalBackend` -- ``concurrent.futures.ProcessPoolExecutor`` with
  the ``forkserver`` start method on Linux (safe with threads, the package
  imported once in the server and then forked), ``spawn`` elsewhere; the
  workers (and the forkserver) ignore SIGINT, so that Ctrl-C reaches only
  the main process, and die with it however it dies (:mod:`mpadrc._procs`:
  a parent-death signal and a watchdog).
* :class:`DaskBackend` -- ``dask.distributed.Client``: an address
  (``tcp://host:port``) of an existing scheduler, or a ``Client`` you made
  (it is left open).  dask reschedules the runs of a lost worker itself.
  An interrupted campaign cancels its outstanding futures; if this process
  is killed, the scheduler drops the futures of its lost client.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import re
import socket
import sys
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from mpadrc.campaign.execute import RunContext, run_one
from mpadrc.campaign.plan import RunSpec
from mpadrc.campaign.records import RunRecord
from mpadrc.errors import InputError

__all__ = ["Backend", "InlineBackend", "LocalBackend", "DaskBackend", "WorkerLost", "default_workers",
           "check_scheduler_address"]

_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.\-]+):([0-9]{1,5})$")


class WorkerLost(RuntimeError):
    """A worker process died (or a Dask worker was lost for good); finished runs are kept."""


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def check_scheduler_address(address: str, name: str = "scheduler") -> str:
    """Validate ``tcp://host:port`` (or ``tls://``); raises InputError naming ``name``.

    Parameters
    ----------
    address : str
        The scheduler's address.
    name : str
        What the message calls it (the library's argument; the CLI passes ``"--scheduler"``).
    """
    if not isinstance(address, str):
        raise InputError(f"{name} must be an address tcp://host:port, got {address!r}")
    m = _ADDRESS.match(address.strip())
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise InputError(f"{name} must be an address tcp://host:port (port 1-65535), got {address!r}")
    return address.strip()


class Backend:
    """Base: ``run(ctx, specs)`` yields records as they finish; a context manager."""

    workers: int = 1

    def __enter__(self) -> Backend:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        """Release processes or connections."""

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Iterator[RunRecord]:  # pragma: no cover
        """Run every spec of ``specs`` with the shared ``ctx``; yield each record as it finishes (any order).

        Parameters
        ----------
        ctx : RunContext
            What every run shares (the study, its scenario, the nominal model).
        specs : sequence of RunSpec
            The runs to do.
        """
        raise NotImplementedError

    def describe(self) -> str:
        """One line for the log: where the runs go."""
        return type(self).__name__


class InlineBackend(Backend):
    """Runs in this process, in index order (for debugging and small tests)."""

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Iterator[RunRecord]:
        """:meth:`Backend.run` in this process, in order; ``ctx`` and ``specs`` as there."""
        for spec in specs:
            yield run_one(ctx, spec)

    def describe(self) -> str:
        """One line for the log."""
        return "this process"


#: BLAS/OpenMP thread pools are pinned to one thread in worker processes: each worker is one run at a
#: time, and the small dense matrices of a run (expm, eig of ~30 x 30) are ~70x slower when two
#: workers' BLAS threads compete for two cores (measured: 15.6 ms vs 0.21 ms per 30 x 30 expm).
#: Dask's nanny does the same for its workers.
BLAS_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


@contextlib.contextmanager
def _single_thread_blas() -> Iterator[None]:
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARS}
    try:
        for k in BLAS_THREAD_VARS:
            os.environ[k] = "1"
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _worker_init(main_pid: int) -> None:
    import warnings

    from mpadrc._procs import child_init
    from mpadrc.controllers import SampledESOWarning

    child_init(main_pid)  # ignore SIGINT (the main process stops us), die with the main process
    # reported in each record's note instead (one line per run on stderr would bury the progress bar)
    warnings.filterwarnings("ignore", category=SampledESOWarning)


@contextlib.contextmanager
def _forkserver_parent() -> Iterator[None]:
    """Name this process to a forkserver started in the block (:mod:`mpadrc._forkserver_preload`).

    Only from the main thread: a parent-death signal fires when the forking *thread* ends.
    """
    import threading

    from mpadrc._procs import FORKSERVER_PARENT_VAR as PARENT_VAR

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    os.environ[PARENT_VAR] = str(os.getpid())
    try:
        yield
    finally:
        os.environ.pop(PARENT_VAR, None)


class LocalBackend(Backend):
    """A local process pool of ``workers`` processes (default: all cores)."""

    def __init__(self, workers: int | None = None) -> None:
        if workers is None:
            workers = default_workers()
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError(f"workers must be an integer >= 1, got {workers!r}")
        self.workers = workers
        method = "forkserver" if sys.platform.startswith("linux") else "spawn"
        ctx = multiprocessing.get_context(method)
        with _single_thread_blas(), _forkserver_parent():
            if method == "forkserver":
                ctx.set_forkserver_preload(["mpadrc._forkserver_preload", "mpadrc.campaign.execute",
                                            "mpadrc.sim.engine", "mpadrc.linear"])
                from multiprocessing import forkserver

                forkserver.ensure_running()  # started now, with the environment below
            self._pool: ProcessPoolExecutor | None = ProcessPoolExecutor(
                max_workers=workers, mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),))
            if method == "spawn":  # pragma: no cover - not Linux: start the workers inside this block
                list(self._pool.map(int, range(workers)))

    def describe(self) -> str:
        """One line for the log: the pool's size."""
        return f"local pool, {self.workers} worker{'s' if self.workers > 1 else ''}"

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Iterator[RunRecord]:
        """:meth:`Backend.run` on the process pool (at most two runs per worker in flight); ``ctx`` and
        ``specs`` as there."""
        from concurrent.futures.process import BrokenProcessPool

        if self._pool is None:
            raise RuntimeError("backend is closed")
        window = 2 * self.workers
        todo = iter(specs)
        pending: set[Future] = set()
        try:
            for spec in todo:
                pending.add(self._pool.submit(run_one, ctx, spec))
                if len(pending) >= window:
                    break
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    yield fut.result()
                    nxt = next(todo, None)
                    if nxt is not None:
                        pending.add(self._pool.submit(run_one, ctx, nxt))
        except BrokenProcessPool:
            raise WorkerLost("a worker process died; the finished runs are kept (use --resume)") from None
        finally:
            for fut in pending:
                fut.cancel()

    def close(self) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list(getattr(pool, "_processes", {}).values() or [])
        pool.shutdown(wait=False, cancel_futures=True)
        for p in procs:  # our own workers: do not wait for runs nobody will collect
            if p.is_alive():
                p.kill()
        for p in procs:
            p.join(timeout=5)


class DaskBackend(Backend):
    """Runs on a Dask distributed cluster.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``tcp://host:port`` of a running scheduler, or a client (left open on close).
    timeout : float
        Seconds to wait for the connection.
    """

    def __init__(self, scheduler: Any, timeout: float = 10.0) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("scheduler needs dask.distributed: pip install 'distributed'") from None
        if isinstance(scheduler, Client):
            self.client, self._own = scheduler, False
        else:
            address = check_scheduler_address(scheduler)
            m = _ADDRESS.match(address)
            host = m.group(2).strip("[]")
            try:  # fail fast on a refused or unresolvable address (Client would retry until its timeout)
                socket.create_connection((host, int(m.group(3))), timeout=timeout).close()
            except OSError as exc:
                raise InputError(f"scheduler: cannot connect to {address}: {exc.strerror or exc}") from None
            try:
                self.client = Client(address, timeout=timeout, set_as_default=False)
            except Exception as exc:  # noqa: BLE001 - any failure to connect is the user's address
                msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise InputError(f"scheduler: cannot connect to {address}: {msg}") from None
            self._own = True
        info = self.client.scheduler_info()
        self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))

    def describe(self) -> str:
        """One line for the log: the scheduler's address and the worker threads."""
        return f"dask cluster at {self.client.scheduler.address}, {self.workers} worker threads"

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Iterator[RunRecord]:
        """:meth:`Backend.run` on the cluster (at most two runs per worker thread in flight); ``ctx`` and
        ``specs`` as there."""
        from distributed import as_completed

        window = 2 * self.workers
        todo = iter(specs)
        first = []
        for spec in todo:
            first.append(self.client.submit(run_one, ctx, spec, pure=False))
            if len(first) >= window:
                break
        ac = as_completed(first, loop=self.client.loop)
        outstanding = set(first)
        try:
            for fut in ac:
                outstanding.discard(fut)
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker, CommClosedError...
                    raise WorkerLost(f"dask: {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}; "
                                     f"the finished runs are kept (use --resume)") from None
                yield rec
                fut.release()
                nxt = next(todo, None)
                if nxt is not None:
                    f = self.client.submit(run_one, ctx, nxt, pure=False)
                    outstanding.add(f)
                    ac.add(f)
        finally:
            if outstanding:  # stopped early (Ctrl-C, SIGTERM, a lost worker): the cluster drops these runs
                with contextlib.suppress(Exception):  # a client already closing
                    self.client.cancel(list(outstanding))

    def close(self) -> None:
        if self._own:
            self.client.close()
