"""The engines' workers: no more than the CPUs and the chunks, and none outlives its run."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import pytest

from knotloom.batch import engines, run


def _running(marker: str) -> list[int]:
    """The processes whose command line mentions ``marker``."""
    try:
        import psutil
    except ImportError:
        found = []
        for entry in Path("/proc").iterdir():
            try:
                if entry.name.isdigit() and marker in (entry / "cmdline").read_text():
                    found.append(int(entry.name))
            except OSError:
                continue
        return found
    return [
        p.pid
        for p in psutil.process_iter(["cmdline", "status"])
        if marker in " ".join(p.info["cmdline"] or ()) and p.info["status"] != "zombie"
    ]


def _census(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    argv = ["census", "--plan", "--max-crossings", "10", "--jobs", "2", "--out", str(out)]
    return subprocess.Popen(
        [sys.executable, "-m", "knotloom", *argv, *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # a signal for it alone, not for the tests
    )


def _wait_for(check: object, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if check():  # type: ignore[operator]
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM], ids=["SIGKILL", "SIGTERM"])
def test_orphaned_workers_die_with_a_killed_census(tmp_path: Path, how: signal.Signals) -> None:
    out = tmp_path / "X.csv"
    census = _census(out)
    try:
        assert _wait_for(lambda: len(_running(str(out))) >= 3, 30), "the workers never started"
        os.kill(census.pid, how)
        _, err = census.communicate(timeout=10)  # ends only once no worker holds the pipe
        assert _wait_for(lambda: not _running(str(out)), 5), "a worker outlived its census"
    finally:  # whatever failed, leave no process behind
        for pid in _running(str(out)):
            os.kill(pid, signal.SIGKILL)
        census.wait()
    if how == signal.SIGTERM:
        assert census.returncode == 143
        assert err.decode().splitlines() == ["knotloom: terminated"]
    else:
        assert census.returncode == -signal.SIGKILL
    assert not out.exists() and (tmp_path / "X.csv.parts").is_dir(), "kept to resume from"


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["ray", "dask"])
def test_orphaned_workers_of_ray_and_dask_let_the_output_end(tmp_path: Path, engine: str) -> None:
    if importlib.util.find_spec({"ray": "ray", "dask": "distributed"}[engine]) is None:
        pytest.skip(f"{engine} is not installed")
    census = _census(tmp_path / "X.csv", "--engine", engine)
    time.sleep(15)  # the local cluster started and working
    os.kill(census.pid, signal.SIGKILL)
    start = time.monotonic()
    census.communicate(timeout=10)
    assert time.monotonic() - start < 5, "its processes hold the dead run's output open"


def test_jobs_capped_at_the_cpu_count_and_the_chunks(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(engines, "cpus", lambda: 2)
    assert engines.workers(64, chunks=10) == 2
    assert engines.workers(64, chunks=1) == 1
    assert engines.workers(0, chunks=5) == 1
    started: list[int] = []
    pool = engines.ProcessPoolExecutor

    def recorded(max_workers: int, **options: object) -> object:
        started.append(max_workers)
        return pool(max_workers=max_workers, **options)  # type: ignore[arg-type]

    monkeypatch.setattr(engines, "ProcessPoolExecutor", recorded)
    assert run(_double, [[1], [2], [3]], jobs=64) == [2, 4, 6]
    assert started == [2], "--jobs 64 starts as many processes as there are CPUs"
    assert run(_double, [[1]], jobs=64) == [2] and started == [2], "one chunk: no pool at all"


def test_cpus_is_what_this_process_may_use() -> None:
    may = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert engines.cpus() == may


def _double(chunk: Sequence[int]) -> list[int]:
    return [2 * x for x in chunk]
