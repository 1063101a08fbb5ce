"""The engines a batch runs on, behind one function, :func:`completed`.

- ``process``: the standard library's process pool (one process with
  ``jobs = 1``); needs nothing installed, and is the default.
- ``ray``: a local Ray cluster of ``jobs`` CPUs, or the cluster at
  ``scheduler`` (``ray://host:10001`` or ``auto``).
- ``dask``: a local Dask cluster of ``jobs`` single-threaded workers, or the
  scheduler at ``scheduler`` (``tcp://host:8786``).

Ray and Dask are the optional extra ``knotloom[engines]``; asking for one that
is not installed is one clear error. Each engine yields a chunk's rows as soon
as they are done, in whatever order they finish.

A local run starts no more workers than :func:`workers` allows: one per CPU
this process may use, and one per chunk. Its workers die with the run: when
the run stops early (an error, Ctrl-C, SIGTERM) it ends them itself, and the
process pool's workers also leave when their parent is killed outright (on
Linux the kernel sends them SIGKILL; elsewhere a thread watches the parent),
so none is left holding the dead run's output open. Ray and Dask's own
processes share their driver's fate the same way.

>>> workers(64, chunks=3) <= 3
True
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Literal, get_args

from knotloom.errors import KnotInputError

__all__ = ["ENGINES", "Engine", "completed", "cpus", "workers"]

Engine = Literal["process", "ray", "dask"]
ENGINES: tuple[Engine, ...] = get_args(Engine)
Work = Callable[[Sequence[Any]], list[Any]]


def completed(
    work: Work,
    chunks: Mapping[int, Sequence[Any]],
    engine: Engine = "process",
    jobs: int = 1,
    scheduler: str | None = None,
) -> Generator[tuple[int, list[Any]], None, None]:
    """(chunk index, rows) for every chunk, as each is done, on at most
    :func:`workers` local workers (a cluster at ``scheduler`` has its own)."""
    if not chunks:
        return
    if not scheduler:
        jobs = workers(jobs, len(chunks))
    if engine == "ray":
        yield from _ray(work, chunks, jobs, scheduler)
    elif engine == "dask":
        yield from _dask(work, chunks, jobs, scheduler)
    elif jobs <= 1:
        for i, chunk in chunks.items():
            yield i, work(chunk)
    else:
        yield from _pool(work, chunks, jobs)


def cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the system
    has one, which a container or ``taskset`` narrows), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS and Windows have no affinity mask
        return max(1, os.cpu_count() or 1)


def workers(jobs: int, chunks: int) -> int:
    """How many local workers ``jobs`` asked for gets: no more than :func:`cpus`
    (more would only take turns on them) nor than ``chunks`` (the rest would
    idle), and at least 1.

    >>> workers(2, chunks=1)
    1
    """
    return max(1, min(jobs, cpus(), chunks))


def _pool(
    work: Work, chunks: Mapping[int, Sequence[Any]], jobs: int
) -> Iterator[tuple[int, list[Any]]]:
    # Forked where the system can (the work need not be importable, and the
    # worker's parent is this process); spawned elsewhere.
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    pool = ProcessPoolExecutor(
        max_workers=jobs,
        mp_context=multiprocessing.get_context(method),
        initializer=_worker_start,
        initargs=(os.getpid(),),
    )
    try:
        with _signals_held():  # the workers start holding them, until they have their own
            futures = {pool.submit(work, chunk): i for i, chunk in chunks.items()}
        for future in as_completed(futures):
            yield futures[future], future.result()
    except BaseException:
        # Stopped early: the running chunks are not waited for, their workers
        # are ended here (shutdown alone would let each finish its chunk), and
        # the pool's own thread is waited for, which then ends at once (left
        # running, it races the interpreter's exit and prints a traceback)
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown()


_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>
_STOPS = {signal.SIGINT, signal.SIGTERM}


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold Ctrl-C and SIGTERM back while the workers are started: a forked
    worker has its parent's handlers until :func:`_worker_start` sets its
    own, and would print the parent's traceback. They come once released."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


def _worker_start(parent: int) -> None:
    """Run in each pool worker first: leave Ctrl-C to the parent (a terminal
    sends it to the whole process group, and the parent ends the pool), take
    SIGTERM's default (a forked worker inherits the parent's handler), and die
    with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOPS)
    if sys.platform.startswith("linux"):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        # the kernel kills this worker when the thread that started it ends;
        # the pool starts its workers from the caller's thread, the main one
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch, args=(parent,), daemon=True, name="knotloom-parent").start()


def _watch(parent: int) -> None:
    """Exit once the parent is gone (its orphans are re-parented), where no
    kernel signal says so."""
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)


def _missing(engine: str, module: str) -> KnotInputError:
    return KnotInputError(
        f"--engine {engine} needs {module}: pip install 'knotloom[engines]' "
        "(the default engine, process, needs nothing)"
    )


def _ray(
    work: Work, chunks: Mapping[int, Sequence[Any]], jobs: int, address: str | None
) -> Iterator[tuple[int, list[Any]]]:
    try:
        import ray
    except ImportError:
        raise _missing("ray", "ray") from None
    started = not ray.is_initialized()
    if started:
        options: dict[str, Any] = {"address": address} if address else {"num_cpus": jobs}
        handlers = _handlers()
        ray.init(include_dashboard=False, log_to_driver=False, **options)
        # Ray's core worker takes SIGINT and SIGTERM over (to log and exit 1);
        # the caller's own handlers, which end the run cleanly, are put back
        for signum, handler in handlers.items():
            signal.signal(signum, handler)
    try:
        # a task is a function, not the functools.partial a census may be given
        remote = ray.remote(num_cpus=1)(_apply)
        pending = {remote.remote(work, chunk): i for i, chunk in chunks.items()}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                yield pending.pop(ref), ray.get(ref)
    finally:
        if started:
            ray.shutdown()


def _apply(work: Work, chunk: Sequence[Any]) -> list[Any]:
    return work(chunk)


def _handlers() -> dict[int, Any]:
    """The Python handlers of SIGINT and SIGTERM, where this thread may set them."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    found = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    return {s: h for s, h in found.items() if h is not None}


def _dask(
    work: Work, chunks: Mapping[int, Sequence[Any]], jobs: int, address: str | None
) -> Iterator[tuple[int, list[Any]]]:
    try:
        from distributed import Client, LocalCluster
        from distributed import as_completed as dask_completed
    except ImportError:
        raise _missing("dask", "dask's distributed") from None
    cluster = None if address else LocalCluster(n_workers=jobs, threads_per_worker=1)
    try:
        with Client(address or cluster) as client:
            futures = {client.submit(work, chunk, pure=False): i for i, chunk in chunks.items()}
            for future in dask_completed(futures):
                yield futures[future], future.result()
    finally:  # its worker processes too when the run stops early
        if cluster is not None:
            cluster.close()
