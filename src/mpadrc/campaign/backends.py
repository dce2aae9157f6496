"""Where runs execute: in this process, on a local process pool, or on a Dask distributed cluster.

Every backend runs the same pure function
(:func:`mpadrc.campaign.execute.run_one`) on the same inputs (the plant objects among them, pickled once for
the workers of a pool or a cluster: :mod:`mpadrc.campaign.given`) and yields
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
  is killed, the scheduler drops the futures of its lost client.  A cluster
  with no worker left does not make the campaign wait forever: after
  :data:`WORKER_WAIT` seconds without any worker (``MPADRC_WORKER_WAIT``
  overrides it) the campaign stops with :class:`WorkerLost`; so does the loss
  of the scheduler, at once, with the client closed without reconnecting.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import re
import socket
import sys
import time
from collections.abc import Generator, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from mpadrc.campaign.execute import RunContext, run_one
from mpadrc.campaign.plan import RunSpec
from mpadrc.campaign.records import RunRecord
from mpadrc.errors import InputError

__all__ = [
    "Backend",
    "InlineBackend",
    "LocalBackend",
    "DaskBackend",
    "WorkerLost",
    "default_workers",
    "check_scheduler_address",
    "WORKER_WAIT",
    "WORKER_WAIT_VAR",
    "worker_wait",
]

#: Seconds a Dask campaign waits for a worker when the cluster has none (every worker gone) before it stops
#: with :class:`WorkerLost` (the finished runs kept).  Long enough for a worker restarted by hand or by a
#: cluster manager; short enough that a campaign whose workers are all dead ends on its own.
WORKER_WAIT = 120.0
#: Environment variable overriding :data:`WORKER_WAIT` (seconds, a number > 0), e.g. for tests.
WORKER_WAIT_VAR = "MPADRC_WORKER_WAIT"
#: Seconds between two looks at the cluster while no run finishes.
_POLL = 0.5

_ADDRESS = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9.\-]+):([0-9]{1,5})$")


class WorkerLost(RuntimeError):
    """The campaign cannot go on: a worker process died, a Dask run failed, the cluster has had no worker for
    :func:`worker_wait` seconds, or the scheduler was lost.  The message says which; finished runs are kept."""


def worker_wait() -> float:
    """Seconds a Dask campaign waits without any worker: ``$MPADRC_WORKER_WAIT`` if set, else
    :data:`WORKER_WAIT` (InputError for a value that is not a number > 0)."""
    text = os.environ.get(WORKER_WAIT_VAR)
    if text is None or not text.strip():
        return WORKER_WAIT
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise InputError(f"{WORKER_WAIT_VAR} must be a number of seconds > 0, got {text!r}")
    return value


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

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Generator[RunRecord, None, None]:  # pragma: no cover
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

    def check(self, ctx: RunContext) -> None:
        """Raise :class:`~mpadrc.errors.InputError` when the runs of ``ctx`` cannot reach this backend's workers:
        its plants do not pickle, or do not unpickle where the runs go (:mod:`mpadrc.campaign.given`); nothing to
        check for the runs of this process.  ``ctx``: the runs' :class:`~mpadrc.campaign.execute.RunContext`."""


def _check_plants(ctx: RunContext, unpickled_there: Any) -> None:
    """:meth:`Backend.check` of a backend whose runs go to other processes: the plants pickle here (once), and
    ``unpickled_there(shipment)`` (one worker's :func:`mpadrc.campaign.given.probe`) says they unpickle there."""
    from mpadrc.campaign import given

    if ctx.plants is None:
        return
    ctx.plants.blob()  # InputError naming what to do when they do not pickle
    why = unpickled_there(ctx.plants)
    if why:
        raise given.unloadable(ctx.plants.plant(None), why)


class InlineBackend(Backend):
    """Runs in this process, in index order (for debugging and small tests)."""

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Generator[RunRecord, None, None]:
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
BLAS_THREAD_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "BLIS_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMEXPR_NUM_THREADS",
)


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
                ctx.set_forkserver_preload(
                    ["mpadrc._forkserver_preload", "mpadrc.campaign.execute", "mpadrc.sim.engine", "mpadrc.linear"]
                )
                from multiprocessing import forkserver

                forkserver.ensure_running()  # started now, with the environment below
            self._pool: ProcessPoolExecutor | None = ProcessPoolExecutor(
                max_workers=workers, mp_context=ctx, initializer=_worker_init, initargs=(os.getpid(),)
            )
            if method == "spawn":  # pragma: no cover - not Linux: start the workers inside this block
                list(self._pool.map(int, range(workers)))

    def describe(self) -> str:
        """One line for the log: the pool's size."""
        return f"local pool, {self.workers} worker{'s' if self.workers > 1 else ''}"

    def check(self, ctx: RunContext) -> None:
        """:meth:`Backend.check`: the plants of ``ctx`` (the runs' context) pickle here and unpickle in a worker of
        the pool."""
        from concurrent.futures.process import BrokenProcessPool

        from mpadrc.campaign.given import probe

        if self._pool is None:
            raise RuntimeError("backend is closed")
        pool = self._pool
        try:
            _check_plants(ctx, lambda shipment: pool.submit(probe, shipment).result())
        except BrokenProcessPool:
            raise WorkerLost("a worker process died") from None

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Generator[RunRecord, None, None]:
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
            raise WorkerLost("a worker process died") from None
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
    wait : float, optional
        Seconds to wait while the cluster has no worker before :class:`WorkerLost` (default
        :func:`worker_wait`).
    """

    def __init__(self, scheduler: Any, timeout: float = 10.0, wait: float | None = None) -> None:
        self.wait = worker_wait() if wait is None else float(wait)
        if not self.wait > 0:
            raise InputError(f"wait must be a number of seconds > 0, got {wait!r}")
        try:
            from distributed import Client
        except ImportError:
            raise InputError("scheduler needs dask.distributed: pip install 'distributed'") from None
        if isinstance(scheduler, Client):
            self.client, self._own = scheduler, False
        else:
            address = check_scheduler_address(scheduler)
            m = _ADDRESS.match(address)
            assert m is not None  # check_scheduler_address matched the same pattern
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
        self._address = str(getattr(self.client.scheduler, "address", "") or scheduler)
        info = self.client.scheduler_info()
        self.workers = max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))

    def describe(self) -> str:
        """One line for the log: the scheduler's address and the worker threads."""
        return f"dask cluster at {self.client.scheduler.address}, {self.workers} worker threads"

    def check(self, ctx: RunContext) -> None:
        """:meth:`Backend.check`: the plants of ``ctx`` (the runs' context) pickle here and unpickle on a worker of
        the cluster."""
        from mpadrc.campaign.given import probe

        _check_plants(ctx, lambda shipment: self.client.submit(probe, shipment, pure=False).result())

    def run(self, ctx: RunContext, specs: Sequence[RunSpec]) -> Generator[RunRecord, None, None]:
        """:meth:`Backend.run` on the cluster (at most two runs per worker thread in flight); ``ctx`` and
        ``specs`` as there.  Raises :class:`WorkerLost` when a run fails on the cluster, when the cluster has had
        no worker for :attr:`wait` seconds, or when the scheduler is lost."""
        import queue

        window = 2 * self.workers
        todo = iter(specs)
        outstanding: set[Any] = set()
        finished: queue.SimpleQueue = queue.SimpleQueue()  # futures put by their done callbacks (any thread)

        def submit() -> bool:
            spec = next(todo, None)
            if spec is not None:
                fut = self.client.submit(run_one, ctx, spec, pure=False)
                outstanding.add(fut)
                fut.add_done_callback(finished.put)
            return spec is not None

        while len(outstanding) < window and submit():
            pass
        idle_since: float | None = None
        try:
            while outstanding:
                try:
                    fut = finished.get(timeout=_POLL)
                except queue.Empty:
                    idle_since = self._check_cluster(idle_since)
                    continue
                if fut not in outstanding:
                    continue
                idle_since = None
                outstanding.discard(fut)
                try:
                    rec = fut.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker, CancelledError (lost scheduler)...
                    if self.client.status != "running":
                        raise WorkerLost(self._lost_scheduler()) from None
                    first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                    raise WorkerLost(f"dask: {type(exc).__name__}{': ' + first if first else ''}") from None
                yield rec
                fut.release()
                submit()
        finally:
            if outstanding and self.client.status == "running":  # stopped early: the cluster drops these runs
                with contextlib.suppress(Exception):  # a client already closing
                    self.client.cancel(list(outstanding))

    def _lost_scheduler(self) -> str:
        return f"dask: lost the connection to the scheduler at {self._address}"

    def _check_cluster(self, idle_since: float | None) -> float | None:
        """While no run finishes: WorkerLost when the scheduler is gone or the cluster has had no worker for
        :attr:`wait` seconds since ``idle_since``; returns when the worker-less wait began (None: workers)."""
        if self.client.status != "running":
            raise WorkerLost(self._lost_scheduler())
        try:  # a scheduler busy with the loss of its workers may answer late: that is no answer, not a loss
            n, silent = len(self.client.nthreads(callback_timeout=min(max(self.wait, 2.0), 10.0))), False
        except Exception:  # noqa: BLE001 - TimeoutError, CommClosedError
            if self.client.status != "running":
                raise WorkerLost(self._lost_scheduler()) from None
            n, silent = 0, True
        if n:
            return None
        now = time.monotonic()
        since = now if idle_since is None else idle_since
        if now - since >= self.wait:
            if silent:
                raise WorkerLost(f"dask: the scheduler at {self._address} has not answered for {self.wait:g} s")
            raise WorkerLost(f"dask: no worker on the cluster for {self.wait:g} s (every worker is gone)")
        return since

    def close(self) -> None:
        """Close the client (one this backend made), without the reconnection attempts and the log of a lost
        scheduler."""
        if not self._own:
            return
        import logging

        # a lost scheduler: the client's reconnection task is cancelled by close() and logs its traceback
        # (~40 lines, at ERROR); the campaign has said what happened in its own words
        logging.disable(logging.CRITICAL)
        try:
            with contextlib.suppress(Exception):
                self.client.close(timeout=2)
        finally:
            logging.disable(logging.NOTSET)
