"""A batch's checkpoint: each finished chunk's rows as one JSON-lines part.

The directory holds ``batch.json``, what the batch is (a plain JSON object the
caller gives, such as the census's range and chunk size), and
``part-NNNNNN.jsonl`` per finished chunk, each written atomically: a line
giving the number of rows, then one JSON object per row. A batch
that finds parts of another batch there refuses them rather than mixing rows.
Rows are frozen dataclasses of one type with plain fields; plain JSON keeps
checkpoints free of the optional Parquet library.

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
from knotloom.files import atomic_path, json_text, load_json, parse_json, read_text

__all__ = ["Parts"]

# the field types a row may have, and what JSON gives back for each
_PLAIN: dict[str, type | tuple[type, ...]] = {
    "int": int,
    "float": (int, float),
    "bool": bool,
    "str": str,
}

_PART = re.compile(r"^part-(\d{6})\.jsonl$")


class Parts:
    """The parts directory of one batch, made (or checked) on creation."""

    def __init__(self, directory: Path, batch: Mapping[str, Any], row: type) -> None:
        self.directory = directory
        self.row = row
        if any(str(f.type) not in _PLAIN for f in dataclasses.fields(row)):
            raise TypeError(f"{row.__name__}: a part keeps only int, float, bool and str fields")
        manifest = directory / "batch.json"
        wanted = json.loads(json.dumps(dict(batch)))
        if manifest.exists():
            try:
                found = load_json(manifest, "batch.json")
            except (OSError, KnotInputError):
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
        return self.directory / f"part-{chunk:06d}.jsonl"

    def write(self, chunk: int, rows: Sequence[Any]) -> None:
        """Keep one finished chunk's rows."""
        lines = [json.dumps({"rows": len(rows)})]  # so that a cut-short part shows
        lines += [json.dumps(dataclasses.asdict(r), ensure_ascii=False) for r in rows]
        with atomic_path(self._path(chunk)) as tmp:
            tmp.write_text("".join(line + "\n" for line in lines))

    def read(self, chunk: int) -> list[Any] | None:
        """The chunk's rows, or None (and the part gone) if the part cannot be
        read as rows of this batch: it is run again rather than trusted."""
        path = self._path(chunk)
        try:
            head, *lines = read_text(path, path.name).splitlines()
            if parse_json(head, path.name) != {"rows": len(lines)}:
                raise ValueError("rows missing")
            return [self._row(parse_json(line, path.name)) for line in lines]
        except (OSError, ValueError, TypeError, KnotInputError):
            path.unlink(missing_ok=True)
            return None

    def _row(self, values: Any) -> Any:
        """A row from its JSON object, each value of its field's plain type."""
        fields = dataclasses.fields(self.row)
        if not isinstance(values, dict) or set(values) != {f.name for f in fields}:
            raise TypeError("not a row of this batch")
        for f in fields:
            kind = _PLAIN[str(f.type)]
            value = values[f.name]
            if not isinstance(value, kind) or (kind is not bool and isinstance(value, bool)):
                raise TypeError(f"{f.name}: not {f.type}")
        return self.row(**values)

    def remove(self) -> None:
        """Delete the directory once the batch's own output is written."""
        shutil.rmtree(self.directory, ignore_errors=True)
