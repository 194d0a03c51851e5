"""Where sweep chunks run: an in-process executor, a process pool, or a Dask cluster.

Every executor here is a :class:`concurrent.futures.Executor`, so the sweep driver of
:mod:`gearsym.numeric.sweeps.sweep` is written once against ``submit`` and futures.  Results never
depend on the executor or on the worker count: the driver cuts the work into chunks fixed by
value index, and each chunk is computed independently and deterministically in whichever
process gets it.

* :class:`SerialExecutor` -- runs each task at ``submit`` time in the calling process (no
  threads, no pickling): the default, and the reference the others must match bit for bit.
* :func:`process_executor` -- a :class:`~concurrent.futures.ProcessPoolExecutor` of ``K``
  workers started with the ``spawn`` method (clean interpreters that import gearsym; no fork of
  a process that may hold threads).  Each worker is warmed up by :func:`warm_up` in its
  initializer: it builds the numeric system and loads (or compiles, once, into numba's on-disk
  cache) the kernel, so the first chunk a worker gets is not charged with compilation.
* :func:`dask_executor` -- ``distributed.Client(address).get_executor()`` for a running Dask
  scheduler (``tcp://host:port``); needs the optional extra ``gearsym[distributed]``.

:func:`make_executor` turns the CLI's ``--workers K`` / ``--scheduler ADDRESS`` into one of
these, as a context manager that shuts the pool (or the client) down on exit.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import threading
from typing import Any, Callable, Iterator

from ...errors import InputError

__all__ = ["SerialExecutor", "process_executor", "dask_executor", "make_executor", "warm_up"]


class SerialExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` that runs every task in the caller, at ``submit``.

    The returned future is already done (its result or its exception is set), so code written
    for a pool works unchanged and the order of execution is the order of submission.

    Example
    -------
    >>> with SerialExecutor() as ex:
    ...     ex.submit(pow, 2, 10).result()
    1024
    """

    def __init__(self) -> None:
        self._shutdown = False
        self._lock = threading.Lock()

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future:
        """Run ``fn(*args, **kwargs)`` now; return a finished future holding its outcome."""
        with self._lock:
            if self._shutdown:
                raise RuntimeError("cannot schedule new futures after shutdown")
        fut: cf.Future = cf.Future()
        fut.set_running_or_notify_cancel()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # delivered through the future, as a pool would
            if isinstance(exc, (KeyboardInterrupt, SystemExit)):
                raise
            fut.set_exception(exc)
        return fut

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Refuse further tasks (nothing is pending: every task ran at submit)."""
        with self._lock:
            self._shutdown = True


def warm_up() -> float:
    """Import gearsym's numeric engine and run a tiny batch, so numba has compiled/loaded it.

    Returns the seconds it took.  Used as the initializer of process workers and by the
    benchmark before anything is timed.

    >>> warm_up() >= 0.0
    True
    """
    import time

    t0 = time.perf_counter()
    from ...params import GearParams
    from ..engine.flow import run_batch

    p = GearParams()
    run_batch(p, (0.0, 0.0), n_transient=1, n_record=1)
    run_batch(p, (0.0, 0.0), n_transient=1, n_record=2, tangent=True, qr=True, cross_capacity=4)
    return time.perf_counter() - t0


def _check_workers(workers: Any) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise InputError(f"workers={workers!r} must be an integer >= 1")
    if workers < 1:
        raise InputError(f"workers={workers} must be an integer >= 1")
    return workers


def process_executor(workers: int, *, mp_context: str = "spawn") -> cf.ProcessPoolExecutor:
    """A process pool of ``workers`` processes, each warmed up by :func:`warm_up` at start.

    Parameters
    ----------
    workers : number of worker processes (>= 1).
    mp_context : multiprocessing start method ("spawn" by default: fresh interpreters that
        import gearsym from the same environment; "forkserver" also works).

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor (use it as a context manager).

    Example
    -------
    >>> with process_executor(1) as ex:          # doctest: +SKIP
    ...     ex.submit(pow, 2, 10).result()
    1024
    """
    workers = _check_workers(workers)
    ctx = multiprocessing.get_context(mp_context)
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=warm_up)


def dask_executor(address: str) -> tuple[cf.Executor, Any]:
    """Connect to the Dask scheduler at ``address``; return ``(executor, client)``.

    The executor is ``client.get_executor()`` (a concurrent.futures.Executor); close the client
    when done.  Workers must be able to import gearsym (same package version installed).

    Raises InputError when dask.distributed is not installed or the scheduler cannot be reached.

    Example
    -------
    >>> ex, client = dask_executor("tcp://127.0.0.1:8786")   # doctest: +SKIP
    """
    if not isinstance(address, str) or not address.strip():
        raise InputError(f"scheduler address {address!r} is empty; give e.g. tcp://host:8786")
    try:
        from distributed import Client
    except ImportError:
        raise InputError(
            "--scheduler needs dask.distributed, which is not installed; "
            "pip install 'gearsym[distributed]'"
        ) from None
    try:
        client = Client(address, timeout="10s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot connect to the Dask scheduler at {address!r}: {exc}") from None
    return client.get_executor(), client


@contextlib.contextmanager
def make_executor(workers: int | None = None, scheduler: str | None = None) -> Iterator[cf.Executor]:
    """The executor for ``--workers K`` / ``--scheduler ADDRESS``, shut down on exit.

    Neither given, or ``workers == 1``: :class:`SerialExecutor`.  ``workers > 1``: a process
    pool.  ``scheduler``: Dask (``workers`` must then be left unset).

    >>> with make_executor() as ex:
    ...     type(ex).__name__
    'SerialExecutor'
    """
    if scheduler is not None and workers is not None:
        raise InputError("give either --workers or --scheduler, not both")
    if scheduler is not None:
        ex, client = dask_executor(scheduler)
        try:
            yield ex
        finally:
            client.close()
        return
    n = 1 if workers is None else _check_workers(workers)
    if n == 1:
        ex = SerialExecutor()
    else:
        ex = process_executor(n)
    try:
        yield ex
    finally:
        ex.shutdown(wait=True, cancel_futures=True)
