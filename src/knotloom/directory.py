"""A directory written as one unit: a reader, or a run killed at any moment,
finds the old contents or the whole new ones, never a mix.

:func:`replacing` yields an empty staging directory; what is written into it
replaces what knotloom wrote in the directory before, all at once, when the
block ends (and nothing changes if it raises). The directory lists the files
knotloom wrote in its :data:`MANIFEST`; every other file in it is the user's,
and is kept.

- A directory that holds only knotloom's files (or is new, or empty) is
  staged in a hidden sibling, ``.DIR.knotloom-tmp-XXXXXXXX``, and swapped with
  the old one in one atomic rename (Linux's ``RENAME_EXCHANGE``; elsewhere two
  renames, whose gap a later run repairs).
- A directory that also holds the user's files (``--force``, or files added to
  a plan), the current directory, a mount point, or one whose parent cannot be
  written is updated in place: the new files are all staged first (so a full
  disk or a failing writer changes nothing), then renamed in one by one, the
  old ones that are not written again removed, and the manifest written last.
  Each file is whole at every moment; only a kill in that last step, which
  does no more than rename files, leaves old and new files side by side, until
  the next run replaces them.

While it writes, a run holds a lock, :func:`locked`, on ``.DIR.knotloom-lock``
beside the directory (inside it if its parent cannot be written): a second run
into the same directory is refused in one line. Taking the lock cleans up what
a killed run left: staging directories and ``.NAME.XXXXXXXX.tmp`` files.

>>> import tempfile, pathlib
>>> plan = pathlib.Path(tempfile.mkdtemp()) / "plan"
>>> with replacing(plan) as staged:
...     _ = (staged / "a.txt").write_text("one")
>>> with replacing(plan) as staged:
...     _ = (staged / "b.txt").write_text("two")
>>> sorted(p.name for p in plan.iterdir()), listed(plan)
(['b.txt', 'knotloom-files.json'], ['b.txt'])
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import re
import shutil
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from knotloom.errors import KnotInputError
from knotloom.files import atomic_path, json_text, load_json, user_umask

__all__ = [
    "MANIFEST",
    "MIN_FREE_BYTES",
    "claim",
    "claim_file",
    "foreign",
    "listed",
    "locked",
    "record",
    "replacing",
    "resolved",
    "write_manifest",
]

MANIFEST = "knotloom-files.json"
#: Free space below which an output directory is refused before any work.
MIN_FREE_BYTES = 1 << 20
_STAGING, _ASIDE, _LOCK = ".knotloom-tmp-", ".knotloom-old-", ".knotloom-lock"
# files.atomic_path's temporary files: "." + the file's name + 8 random characters
_TEMP = re.compile(r"^\..+\.[a-z0-9_]{8}\.tmp$")


def resolved(directory: Path) -> Path:
    """``directory``, or where it points if it is a symbolic link (the link is
    the user's: the plan goes where it points, and the link stays). A link
    that points nowhere is one line for the user.

    >>> resolved(Path("/tmp/knotloom-no-such-dir")) == Path("/tmp/knotloom-no-such-dir")
    True
    """
    if not directory.is_symlink():
        return directory
    target = directory.resolve()
    if not target.exists():
        raise KnotInputError(
            f"{directory} is a symbolic link to {os.readlink(directory)}, which does not exist"
        )
    return target


def listed(directory: Path) -> list[str]:
    """The files :data:`MANIFEST` says knotloom wrote in ``directory``
    (paths relative to it; none for a missing or unreadable manifest)."""
    try:
        files = load_json(directory / MANIFEST, "manifest").get("files", [])
    except (OSError, KnotInputError, AttributeError):
        return []
    return [f for f in files if isinstance(f, str)] if isinstance(files, list) else []


def foreign(directory: Path) -> list[str]:
    """What in ``directory`` knotloom did not write: neither listed in its
    manifest nor a temporary file of a killed run (relative paths; a folder
    is foreign as a whole only when nothing in it is knotloom's)."""
    if not directory.is_dir():
        return []
    names = set(listed(directory)) | {MANIFEST, _LOCK}
    return _foreign(directory, "", {n.rstrip("/") for n in names})


def _foreign(directory: Path, prefix: str, names: set[str]) -> list[str]:
    found = []
    for entry in os.scandir(directory):
        rel = prefix + entry.name
        if rel in names or _TEMP.match(entry.name) or entry.name.startswith(_STAGING):
            continue
        if not entry.is_dir(follow_symlinks=False):
            found.append(rel)
        elif any(n.startswith(rel + "/") for n in names):  # a folder knotloom writes in
            found += _foreign(Path(entry.path), rel + "/", names)
        elif any(os.scandir(entry.path)):  # an empty one holds nothing to lose
            found.append(rel + "/")
    return found


def _inside(directory: Path, name: str) -> Path | None:
    """``directory / name`` if that names something strictly inside it (a
    manifest from elsewhere may name ``..`` or ``/etc``: such names are not
    followed)."""
    path = directory / name
    if not name or path.name in ("", ".", ".."):
        return None
    parent = path.parent.resolve()
    return path if parent.is_relative_to(directory.resolve()) else None


def _writable(path: Path) -> bool:
    try:
        with tempfile.TemporaryFile(dir=path):
            return True
    except OSError:
        return False


def _lock_path(directory: Path) -> Path:
    """Beside the directory, where the lock outlives its swaps; inside it when
    its parent cannot be written (the directory is then written in place)."""
    parent = directory.parent
    if _writable(parent):
        return parent / f".{directory.name}{_LOCK}"
    return directory / _LOCK


_HELD: dict[Path, int] = {}  # lock path -> depth: this process's own locks are re-entrant


@contextlib.contextmanager
def locked(directory: Path) -> Iterator[None]:
    """Hold ``directory``'s lock in the block, or raise
    :class:`~knotloom.errors.KnotInputError` (one line) if another run holds it.
    Taking it first cleans up after a killed run. The lock file is removed
    when released, and a run that opened a removed one tries again."""
    directory = resolved(directory)
    path = _lock_path(directory)
    if path in _HELD:
        _HELD[path] += 1
        try:
            yield
        finally:
            _HELD[path] -= 1
        return
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666 & ~user_umask())
        except OSError as error:
            raise KnotInputError(f"{directory} cannot be written: {error.strerror}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.read(fd, 32).decode(errors="replace").strip()
            os.close(fd)
            raise KnotInputError(
                f"{directory} is being written by another knotloom run"
                + (f" (process {holder})" if holder.isdigit() else "")
                + ": wait for it to finish, or give another directory"
            ) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # released and removed between our open and lock: again
    try:
        os.ftruncate(fd, 0)
        os.write(fd, str(os.getpid()).encode())
        _HELD[path] = 1
        _clean(directory)
        yield
    finally:
        _HELD.pop(path, None)
        with contextlib.suppress(OSError):
            path.unlink()  # while still held, so no one locks a file about to go
        os.close(fd)


def _clean(directory: Path) -> None:
    """Remove what a killed run left; put back a directory it had moved aside
    (two renames that a kill came between: the first is undone)."""
    parent, name = directory.parent, directory.name
    with contextlib.suppress(OSError):
        for entry in sorted(os.scandir(parent), key=lambda e: e.name):
            if entry.name.startswith(f".{name}{_ASIDE}") and not directory.exists():
                os.rename(entry.path, directory)
        for entry in os.scandir(parent):
            if entry.name.startswith((f".{name}{_STAGING}", f".{name}{_ASIDE}")):
                shutil.rmtree(entry.path, ignore_errors=True)
    if not directory.is_dir():
        return
    names = {n.rstrip("/") for n in listed(directory)}
    for folder in {directory} | {
        p for n in names if "/" in n and (p := _inside(directory, n.split("/")[0])) is not None
    }:
        with contextlib.suppress(OSError):
            for entry in os.scandir(folder):
                if entry.name.startswith(_STAGING):
                    shutil.rmtree(entry.path, ignore_errors=True)
                elif _TEMP.match(entry.name) and entry.is_file(follow_symlinks=False):
                    os.unlink(entry.path)


@contextlib.contextmanager
def claim(directory: Path, force: bool = False) -> Iterator[Path]:
    """Check, before any work, that knotloom may write into ``directory`` and
    can, and hold its lock for the block; yields the directory to write (a
    link's target). Refused in one line: a file, a link to nothing, a directory
    holding files but no :data:`MANIFEST` (knotloom did not write it) unless
    ``force``, one that cannot be made or written, a full disk, and a
    directory another run is writing. A directory the claim made is taken
    away again if it is still empty when the block ends (a run that failed)."""
    if directory.is_symlink() or directory.exists():
        directory = resolved(directory)
        if not directory.is_dir():
            raise KnotInputError(f"{directory} is a file, not a directory")
    existed = directory.exists()
    if existed and not force and not (directory / MANIFEST).exists() and foreign(directory):
        raise KnotInputError(
            f"{directory} holds files knotloom did not write: give a new or empty directory, "
            "or --force to write beside them"
        )
    try:
        _probe(directory, directory)
        with locked(directory):
            yield directory
    finally:
        if not existed and directory.is_dir() and not any(directory.iterdir()):
            directory.rmdir()


def claim_file(path: Path) -> Path:
    """Check, before any work, that a file can be written at ``path`` (made
    with its folders, or replaced); returns the path to write, a link's
    target. Refused in one line: a directory there, a file where a folder
    should be, a folder that cannot be written, a full disk."""
    if path.is_symlink():
        path = path.resolve()
    if path.is_dir():
        raise KnotInputError(f"{path} is a directory, not a file")
    for parent in path.parents:
        if parent.exists() and not parent.is_dir():
            raise KnotInputError(f"{path}: {parent} is a file, not a directory")
    _probe(path.parent, path)
    return path


def _probe(directory: Path, named: Path) -> None:
    """Make ``directory`` and write a file in it, and see that its disk has
    room; else one line for the user about ``named``."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=directory):
            pass
        space = os.statvfs(directory)
    except OSError as error:
        raise KnotInputError(f"{named} cannot be written: {error.strerror}") from None
    free = space.f_bavail * space.f_frsize
    if free < MIN_FREE_BYTES:
        raise KnotInputError(
            f"{named} cannot be written: no space left on its device ({free >> 10} KiB free)"
        )


@contextlib.contextmanager
def replacing(directory: Path) -> Iterator[Path]:
    """Yield an empty staging directory; when the block ends, what it holds
    replaces knotloom's files in ``directory`` as one unit and is listed in
    its :data:`MANIFEST`. If the block raises, ``directory`` is untouched; an
    :class:`OSError` in it (a full disk) becomes one line for the user."""
    directory = resolved(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    with locked(directory):
        swap = _swappable(directory)
        if swap:
            prefix, where = f".{directory.name}{_STAGING}", directory.parent
        else:
            directory.mkdir(exist_ok=True)
            prefix, where = _STAGING, directory
        staged = Path(tempfile.mkdtemp(prefix=prefix, dir=where))
        try:
            try:
                yield staged
                files = _files(staged)
                write_manifest(staged, files)
            except OSError as error:
                file = f" ({error.filename})" if error.filename else ""
                raise KnotInputError(
                    f"{directory} cannot be written: {error.strerror or error}{file}; "
                    "it is left as it was"
                ) from None
            old = _swap(staged, directory) if swap else None
            if old is None:
                _move_in(staged, directory, files)
            elif old != staged:
                shutil.rmtree(old, ignore_errors=True)
        finally:
            shutil.rmtree(staged, ignore_errors=True)


def record(directory: Path, written: list[Path]) -> None:
    """List ``written`` in ``directory``'s manifest beside what it listed (a
    command that adds files to a plan, such as ``simulate``)."""
    with locked(directory):
        new = [p.relative_to(directory).as_posix() for p in written]
        write_manifest(directory, sorted(set(listed(directory)) | set(new)))


def write_manifest(directory: Path, files: list[str]) -> None:
    """Write ``directory``'s :data:`MANIFEST`, listing ``files``."""
    with atomic_path(directory / MANIFEST) as tmp:
        tmp.write_text(json_text({"schema": "knotloom.files/1", "files": files}) + "\n")


def _files(staged: Path) -> list[str]:
    return sorted(p.relative_to(staged).as_posix() for p in staged.rglob("*") if not p.is_dir())


def _swappable(directory: Path) -> bool:
    """Whether ``directory`` can be replaced whole: it holds knotloom's files
    alone, is no mount point, holds no one's current directory (a shell there
    would be left in the removed old one), and its parent can be written."""
    if not directory.exists():
        return _writable(directory.parent)
    try:
        here = Path.cwd().resolve()
    except OSError:  # the current directory was removed
        here = Path("/")
    if os.path.ismount(directory) or here.is_relative_to(directory.resolve()):
        return False
    return not foreign(directory) and _writable(directory.parent)


def _swap(staged: Path, directory: Path) -> Path | None:
    """Put ``staged`` in ``directory``'s place; where the old contents now are
    (to be removed), or None if this file system cannot swap them (the
    caller then writes in place)."""
    mode = stat.S_IMODE(directory.stat().st_mode) if directory.exists() else 0o777 & ~user_umask()
    staged.chmod(mode)  # mkdtemp's 0700 is not what the user's directory had
    if not directory.exists():
        os.rename(staged, directory)
        return staged
    try:
        _exchange(staged, directory)
        old = staged
    except OSError as error:
        if error.errno in (errno.EBUSY, errno.EPERM, errno.EACCES):
            return None
        if error.errno not in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EXDEV):
            raise
        old = Path(tempfile.mkdtemp(prefix=f".{directory.name}{_ASIDE}", dir=directory.parent))
        try:
            os.rename(directory, old)  # onto the empty directory just made
        except OSError:
            old.rmdir()
            return None
        os.rename(staged, directory)  # a kill between the two: the next run renames old back
    _keep_late_files(old, directory)
    return old


def _exchange(a: Path, b: Path) -> None:
    """Swap two paths atomically (Linux's renameat2 with RENAME_EXCHANGE)."""
    if not sys.platform.startswith("linux"):
        raise OSError(errno.ENOSYS, "no atomic exchange here")
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    if not hasattr(libc, "renameat2"):
        raise OSError(errno.ENOSYS, "no renameat2 in this C library")
    at_fdcwd, rename_exchange = -100, 2
    if libc.renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange):
        code = ctypes.get_errno()
        raise OSError(code, os.strerror(code), str(b))


def _keep_late_files(old: Path, directory: Path) -> None:
    """Files that appeared in the old directory after it was judged knotloom's
    alone are the user's: they move into the new one rather than be removed."""
    for rel in foreign(old):
        source, target = old / rel.rstrip("/"), directory / rel.rstrip("/")
        if not target.exists():
            target.parent.mkdir(parents=True, exist_ok=True)
            os.rename(source, target)


def _move_in(staged: Path, directory: Path, files: list[str]) -> None:
    """The in-place update: each staged file renamed over its old one, the
    old files not written again removed, the manifest last."""
    for name in files:
        (directory / name).parent.mkdir(parents=True, exist_ok=True)
        os.replace(staged / name, directory / name)
    for name in set(listed(directory)) - set(files):
        stale = _inside(directory, name.rstrip("/"))
        if stale is None:
            continue  # a list that names files elsewhere is not followed
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale, ignore_errors=True)
        else:
            stale.unlink(missing_ok=True)
        folder = stale.parent
        while folder != directory and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
            folder = folder.parent
    write_manifest(directory, files)
