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
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Literal, get_args

from knotloom.errors import KnotInputError

__all__ = ["ENGINES", "Engine", "completed"]

Engine = Literal["process", "ray", "dask"]
ENGINES: tuple[Engine, ...] = get_args(Engine)
Work = Callable[[Sequence[Any]], list[Any]]


def completed(
    work: Work,
    chunks: Mapping[int, Sequence[Any]],
    engine: Engine = "process",
    jobs: int = 1,
    scheduler: str | None = None,
) -> Iterator[tuple[int, list[Any]]]:
    """(chunk index, rows) for every chunk, as each is done."""
    if not chunks:
        return
    if engine == "ray":
        yield from _ray(work, chunks, jobs, scheduler)
    elif engine == "dask":
        yield from _dask(work, chunks, jobs, scheduler)
    elif jobs <= 1:
        for i, chunk in chunks.items():
            yield i, work(chunk)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = {pool.submit(work, chunk): i for i, chunk in chunks.items()}
            for future in as_completed(futures):
                yield futures[future], future.result()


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
        ray.init(include_dashboard=False, log_to_driver=False, **options)
    try:
        remote = ray.remote(num_cpus=1)(work)
        pending = {remote.remote(chunk): i for i, chunk in chunks.items()}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                yield pending.pop(ref), ray.get(ref)
    finally:
        if started:
            ray.shutdown()


def _dask(
    work: Work, chunks: Mapping[int, Sequence[Any]], jobs: int, address: str | None
) -> Iterator[tuple[int, list[Any]]]:
    try:
        from distributed import Client, LocalCluster
        from distributed import as_completed as dask_completed
    except ImportError:
        raise _missing("dask", "dask's distributed") from None
    cluster = None if address else LocalCluster(n_workers=jobs, threads_per_worker=1)
    with Client(address or cluster) as client:
        futures = {client.submit(work, chunk, pure=False): i for i, chunk in chunks.items()}
        for future in dask_completed(futures):
            yield futures[future], future.result()
    if cluster is not None:
        cluster.close()
