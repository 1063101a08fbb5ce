"""A batch's checkpoint: each finished chunk's rows as one Parquet part.

The directory holds ``batch.json``, what the batch is (a plain JSON object the
caller gives, such as the census's range and chunk size), and
``part-NNNNNN.parquet`` per finished chunk, each written atomically. A batch
that finds parts of another batch there refuses them rather than mixing rows.
Rows are frozen dataclasses of one type, stored a column per field.

>>> import tempfile, pathlib, dataclasses
>>> @dataclasses.dataclass(frozen=True)
... class Row:
...     name: str
...     m: int
>>> parts = Parts(pathlib.Path(tempfile.mkdtemp()) / "p", {"census": 1}, Row)
>>> parts.write(0, [Row("3_1", 1)])
>>> parts.finished(), parts.read(0)
([0], [Row(name='3_1', m=1)])
"""

from __future__ import annotations

import dataclasses
import json
import re
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from knotloom.errors import KnotInputError
from knotloom.files import atomic_path, json_text

__all__ = ["Parts"]

_PART = re.compile(r"^part-(\d{6})\.parquet$")


class Parts:
    """The parts directory of one batch, made (or checked) on creation."""

    def __init__(self, directory: Path, batch: Mapping[str, Any], row: type) -> None:
        self.directory = directory
        self.row = row
        manifest = directory / "batch.json"
        wanted = json.loads(json.dumps(dict(batch)))
        if manifest.exists():
            try:
                found = json.loads(manifest.read_text())
            except (OSError, ValueError):
                found = None
            if found != wanted:
                raise KnotInputError(
                    f"{directory} holds the parts of another batch ({found}): "
                    "remove it, or write this one elsewhere"
                )
        else:
            with atomic_path(manifest) as tmp:
                tmp.write_text(json_text(wanted) + "\n")

    def finished(self) -> list[int]:
        """The chunks whose part is written, in order."""
        found = (_PART.match(p.name) for p in self.directory.iterdir())
        return sorted(int(m.group(1)) for m in found if m)

    def _path(self, chunk: int) -> Path:
        return self.directory / f"part-{chunk:06d}.parquet"

    def write(self, chunk: int, rows: Sequence[Any]) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        names = [f.name for f in dataclasses.fields(self.row)]
        columns = {n: [getattr(r, n) for r in rows] for n in names}
        schema = None if rows else pa.schema([(n, pa.null()) for n in names])
        with atomic_path(self._path(chunk)) as tmp:
            pq.write_table(pa.table(columns, schema=schema), tmp)

    def read(self, chunk: int) -> list[Any] | None:
        """The chunk's rows, or None (and the part gone) if the part cannot be
        read as rows of this batch: it is run again rather than trusted."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        try:
            data = pq.read_table(self._path(chunk)).to_pylist()
            return [self.row(**row) for row in data]
        except (OSError, pa.ArrowException, TypeError):
            self._path(chunk).unlink(missing_ok=True)
            return None

    def remove(self) -> None:
        """Delete the directory once the batch's own output is written."""
        shutil.rmtree(self.directory, ignore_errors=True)
