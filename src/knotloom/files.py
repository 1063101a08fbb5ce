"""Atomic file writing: a reader sees the old file or the whole new one, never half."""

from __future__ import annotations

import csv
import json
import os
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "json_text", "plural", "user_umask", "write_rows"]


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it over ``path`` on success,
    with the permissions a new file gets from the user's umask (``mkstemp``
    makes it private, 0600, which a file written for the user should not be).

    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        if tmp.exists():  # a writer may have put a directory or nothing there
            tmp.chmod(0o666 & ~user_umask())
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


def plural(count: int, noun: str, nouns: str | None = None) -> str:
    """``count`` and the noun in the number it takes.

    >>> plural(1, "pull"), plural(2, "pull"), plural(0, "re-grasp")
    ('1 pull', '2 pulls', '0 re-grasps')
    """
    return f"{count} {noun if count == 1 else nouns or noun + 's'}"


def user_umask() -> int:
    """The process's umask."""
    mask = os.umask(0)  # the only way to read it is to set it, so set it straight back
    os.umask(mask)
    return mask


def json_text(value: object, indent: int = 0) -> str:
    """JSON with two-space indents, lists without nested objects kept on one line.

    >>> print(json_text({"code": [[1, "+"], [2, "-"]], "m": 1}))
    {
      "code": [[1, "+"], [2, "-"]],
      "m": 1
    }
    """
    if isinstance(value, dict) and value:
        pad = "  " * (indent + 1)
        items = [f"{pad}{json.dumps(str(k))}: {json_text(v, indent + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
    if isinstance(value, list | tuple) and any(isinstance(v, dict) for v in value):
        pad = "  " * (indent + 1)
        items = [pad + json_text(v, indent + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + "  " * indent + "]"
    return json.dumps(value, ensure_ascii=False)


def write_rows(path: Path, columns: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
    """Write a table atomically: Parquet for a ``.parquet`` path, else CSV.

    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "rows.csv"
    >>> write_rows(target, ("name", "m"), [("3_1", 1)])
    >>> target.read_text().split()
    ['name,m', '3_1,1']
    """
    with atomic_path(path) as tmp:
        if path.suffix == ".parquet":
            import pyarrow as pa  # heavy, and only the Parquet output needs it
            import pyarrow.parquet as pq

            data = {c: [row[i] for row in rows] for i, c in enumerate(columns)}
            pq.write_table(pa.table(data), tmp)
            return
        with tmp.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(columns)
            writer.writerows(rows)
