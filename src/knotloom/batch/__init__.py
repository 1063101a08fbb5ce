"""Running a batch of chunks: on an engine, checkpointed, resumable.

:func:`run` is the front door: it runs ``work`` over each chunk on one of the
interchangeable engines of :mod:`~knotloom.batch.engines` (the built-in process
pool, or Ray or Dask where installed) and, given a directory, keeps each
finished chunk's rows there as a Parquet part (:mod:`~knotloom.batch.parts`),
so that a run killed halfway resumes with no row lost and none twice.

>>> run(lambda chunk: [x * x for x in chunk], [[1, 2], [3]])
[1, 4, 9]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from contextlib import closing
from typing import Any

from knotloom.batch.engines import ENGINES, Engine, completed
from knotloom.batch.parts import Parts

__all__ = ["ENGINES", "Engine", "Parts", "run"]


def run(
    work: Callable[[Sequence[Any]], list[Any]],
    chunks: Sequence[Sequence[Any]],
    engine: Engine = "process",
    jobs: int = 1,
    parts: Parts | None = None,
    progress: Callable[[int], object] | None = None,
    scheduler: str | None = None,
) -> list[Any]:
    """``work`` over every chunk, the rows in chunk order.

    Chunks whose part ``parts`` already holds are read back, not run again
    (``progress`` hears of them first); each chunk run is written to ``parts``
    as soon as it is done, before the next one is taken.
    """
    done: dict[int, list[Any]] = {}
    if parts is not None:
        for i in parts.finished():
            rows = parts.read(i)
            if rows is not None and i < len(chunks):
                done[i] = rows
                if progress:
                    progress(len(chunks[i]))
    todo = [i for i in range(len(chunks)) if i not in done]
    # closed on the way out, so that a run stopped here ends its workers at once
    with closing(completed(work, {i: chunks[i] for i in todo}, engine, jobs, scheduler)) as each:
        for i, rows in each:
            if parts is not None:
                parts.write(i, rows)
            done[i] = rows
            if progress:
                progress(len(chunks[i]))
    return [row for i in range(len(chunks)) for row in done[i]]
