"""Files in and out: atomic writing, so that a reader sees the old file or the
whole new one, never half; bounded reading, so that a file from elsewhere
(a device, a FIFO, a huge or deeply nested JSON file) is refused in one line
instead of hanging or crashing.

>>> import tempfile, pathlib
>>> target = pathlib.Path(tempfile.mkdtemp()) / "deep.json"
>>> _ = target.write_text("[" * 100 + "]" * 100)
>>> load_json(target, "curve file")
Traceback (most recent call last):
...
knotloom.errors.KnotInputError: curve file ...deep.json: nested more than 64 deep
"""

from __future__ import annotations

import csv
import json
import os
import re
import stat
import sys
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from knotloom.errors import KnotInputError

__all__ = [
    "MAX_FILE_BYTES",
    "MAX_JSON_DEPTH",
    "atomic_path",
    "clipped",
    "json_text",
    "load_json",
    "parse_json",
    "plural",
    "read_bounded",
    "read_text",
    "text_of",
    "user_umask",
    "write_rows",
]

MAX_FILE_BYTES = 64 * 2**20
"""The most knotloom reads of one file: 64 MiB, a code of two million crossings
or a curve of a million points."""

MAX_JSON_DEPTH = 64
"""The deepest nesting of lists and objects a JSON file may have; knotloom's own
files need fewer than ten levels."""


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


def clipped(text: str, width: int = 40) -> str:
    """``text`` cut to ``width`` characters, with an ellipsis where it was cut,
    and any character that is not printable (a newline, a control character)
    written as its escape, so that a message quoting the user's input stays
    one readable line.

    >>> clipped("1+ 2- 3+"), clipped("x" * 50, 10), clipped("a" + chr(10) + "b")
    ('1+ 2- 3+', 'xxxxxxxxx…', 'a\\\\nb')
    """
    if not text.isprintable():
        text = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text[: width * 4])
    return text if len(text) <= width else text[: width - 1] + "…"


def _size(limit: int) -> str:
    return f"{limit // 2**20} MiB" if limit >= 2**20 else f"{limit} bytes"


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def read_bounded(path: str | os.PathLike[str], what: str, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the regular file at ``path``, at most ``limit`` of them.

    A device (``/dev/zero``), a FIFO, a directory, a missing or unreadable file,
    or one larger than ``limit`` is a :class:`~knotloom.errors.KnotInputError`
    naming ``what`` the file was meant to be. The file is opened non-blocking,
    so a FIFO put in its place after the check cannot block the read.

    >>> read_bounded("/dev/zero", "curve")
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: cannot read curve /dev/zero: it is a device, not a regular file
    """
    where = f"{what} {clipped(os.fspath(path), 300)}"  # one line, whatever the name holds
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise KnotInputError(f"cannot read {where}: it is {_kind(mode)}, not a regular file")
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise KnotInputError(f"cannot read {where}: no such file") from None
    except OSError as error:
        raise KnotInputError(f"cannot read {where}: {error.strerror or error}") from None
    chunks: list[bytes] = []
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):  # replaced between the stat and the open
            raise KnotInputError(f"cannot read {where}: it is {_kind(mode)}, not a regular file")
        total = 0
        while chunk := os.read(fd, min(2**20, limit + 1 - total)):
            chunks.append(chunk)
            total += len(chunk)
            if total > limit:
                raise KnotInputError(f"cannot read {where}: it is larger than {_size(limit)}")
    except OSError as error:
        raise KnotInputError(f"cannot read {where}: {error.strerror or error}") from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def text_of(data: bytes, what: str, limit: int = MAX_FILE_BYTES) -> str:
    """``data`` decoded as UTF-8 (a byte-order mark is dropped), or a one-line
    :class:`~knotloom.errors.KnotInputError`: more than ``limit`` bytes, UTF-16
    or anything else that is not UTF-8.

    >>> text_of(b"\\xef\\xbb\\xbf1+ 1-", "code")
    '1+ 1-'
    >>> text_of("1+ 1-".encode("utf-16"), "code")
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: code: UTF-16 text; save it as UTF-8
    """
    if len(data) > limit:
        raise KnotInputError(f"{what}: larger than {_size(limit)}")
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise KnotInputError(f"{what}: UTF-16 text; save it as UTF-8")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise KnotInputError(f"{what}: not UTF-8 text (byte {error.start + 1})") from None


def read_text(path: str | os.PathLike[str], what: str, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes
    (:func:`read_bounded`, then :func:`text_of`)."""
    return text_of(read_bounded(path, what, limit), f"{what} {os.fspath(path)}", limit)


def _constant(name: str) -> float:
    raise ValueError(name)  # NaN, Infinity, -Infinity: refused by parse_json


def parse_json(text: str, what: str) -> Any:
    """The JSON value of ``text``, with every number finite and within float
    range, nested at most :data:`MAX_JSON_DEPTH` deep; anything else is a
    one-line :class:`~knotloom.errors.KnotInputError` starting with ``what``.

    >>> parse_json('{"points": [[0, 1e400, 2]]}', "curve.json")
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: curve.json: a number at points[0][1] is beyond float range
    >>> parse_json("[NaN]", "curve.json")
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: curve.json: NaN is not a finite number
    """
    try:
        value = json.loads(text, parse_constant=_constant)
    except json.JSONDecodeError as error:
        raise KnotInputError(
            f"{what}: not valid JSON ({error.msg}, line {error.lineno} column {error.colno})"
        ) from None
    except RecursionError:
        raise KnotInputError(f"{what}: nested more than {MAX_JSON_DEPTH} deep") from None
    except ValueError as error:  # a constant, or an integer beyond int's digit limit
        name = str(error)
        if name in ("NaN", "Infinity", "-Infinity"):
            raise KnotInputError(f"{what}: {name} is not a finite number") from None
        raise KnotInputError(
            f"{what}: a number has more than {sys.get_int_max_str_digits()} digits"
        ) from None
    problem = _unfit(value, texts=_SURROGATE.search(text) is not None)
    if problem is not None:
        raise KnotInputError(f"{what}: {problem}")
    return value


_FLOAT_MAX = sys.float_info.max
_SURROGATE = re.compile(r"\\u[dD][89a-fA-F]")  # how JSON text can hold a lone surrogate


def _unfit(value: Any, texts: bool = False) -> str | None:
    """What makes a parsed JSON value unfit, or None: nesting beyond the limit,
    a number beyond float range, with ``texts`` a string that is no Unicode
    text (a lone surrogate: it could not be written out again). Walked with a
    stack, not recursion; the place of a bad number is found by a second,
    slower walk."""
    stack: list[tuple[Any, int]] = [([value], -1)]
    pop, push = stack.pop, stack.append
    while stack:
        node, depth = pop()
        if depth >= MAX_JSON_DEPTH:
            return f"nested more than {MAX_JSON_DEPTH} deep"
        for item in node.values() if type(node) is dict else node:
            kind = type(item)
            if kind is float:
                if item - item:  # NaN for infinity: an overflowed literal
                    return f"a number at {_where(value)} is beyond float range"
            elif kind is list or kind is dict:
                push((item, depth + 1))
            elif kind is int and not -_FLOAT_MAX <= item <= _FLOAT_MAX:
                return f"a number at {_where(value)} is beyond float range"
            elif texts and kind is str and not item.isascii():
                try:
                    item.encode("utf-8")
                except UnicodeEncodeError:
                    return f"{clipped(ascii(item))} is not Unicode text"
    return None


def _where(value: Any) -> str:
    """The path of the first number beyond float range in ``value``, as
    ``points[3][1]``."""
    stack: list[tuple[Any, str]] = [(value, "")]
    while stack:
        node, at = stack.pop()
        if isinstance(node, dict | list):
            items = node.items() if isinstance(node, dict) else enumerate(node)
            named = [(v, f"{at}[{k}]" if isinstance(k, int) else f"{at}.{clipped(k, 20)}")
                     for k, v in items]  # fmt: skip
            stack.extend(reversed(named))
        elif type(node) in (int, float) and not -_FLOAT_MAX <= node <= _FLOAT_MAX:
            return at.lstrip(".") or "the top"
    return "?"


def load_json(path: str | os.PathLike[str], what: str, limit: int = MAX_FILE_BYTES) -> Any:
    """The JSON value of a regular file: :func:`read_text`, then :func:`parse_json`."""
    return parse_json(read_text(path, what, limit), f"{what} {os.fspath(path)}")
