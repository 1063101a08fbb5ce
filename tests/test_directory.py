"""A plan directory written as one unit, its lock, and output problems found before planning."""

from __future__ import annotations

import contextlib
import errno
import json
import os
import random
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from knotloom import directory as unit
from knotloom.cli import main
from knotloom.directory import MANIFEST, claim, foreign, listed, locked, record, replacing


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def contents(d: Path) -> dict[str, bytes]:
    """Every file under ``d``, by its path relative to ``d``."""
    return {
        p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()
    }


@contextlib.contextmanager
def mounted(where: Path, options: str) -> Iterator[None]:
    """A tmpfs at ``where`` (root alone may mount one: skipped otherwise)."""
    where.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True
    )
    if done.returncode:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    try:
        yield
    finally:
        subprocess.run(["umount", str(where)], check=True)


def one_line(code: int, out: str, err: str) -> str:
    assert code == 2 and not out and len(err.strip().splitlines()) == 1, err
    return err


# --- output problems, found before the planning runs


def test_a_dangling_symlink_as_out_is_one_line_before_planning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    link = tmp_path / "plan"
    link.symlink_to(tmp_path / "nowhere")
    err = one_line(*run(capsys, "plan", "3_1", "--out", str(link)))
    assert "symbolic link" in err and "does not exist" in err
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()


def test_a_symlink_to_a_directory_gets_the_plan_and_stays_a_link(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    (tmp_path / "real").mkdir()
    link = tmp_path / "plan"
    link.symlink_to("real")
    for knot in ("3_1", "4_1"):
        assert run(capsys, "plan", knot, "--out", str(link))[0] == 0
        assert link.is_symlink() and json.loads((link / "plan.json").read_text())["knot"] == knot


@pytest.mark.parametrize("where", ["directory", "mount"])
def test_a_read_only_out_is_one_line_before_planning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, where: str
) -> None:
    ro = tmp_path / "ro"
    if where == "mount":
        ctx: contextlib.AbstractContextManager[None] = mounted(ro, "ro,size=64k")
    elif os.geteuid() == 0:
        pytest.skip("root writes into a read-only directory: the mount case covers it")
    else:
        ro.mkdir()
        ro.chmod(0o555)
        ctx = contextlib.nullcontext()
    with ctx:
        for out in (ro, ro / "plan"):
            err = one_line(*run(capsys, "plan", "3_1", "--out", str(out)))
            assert "cannot be written" in err
        assert not any(ro.iterdir())


def _without_root_rights() -> None:
    """In a child about to run knotloom as root: drop the capabilities that let
    root write where the permissions say no (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH)."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    for capability in (1, 2):
        if libc.prctl(24, capability, 0, 0, 0):  # PR_CAPBSET_DROP
            raise OSError(ctypes.get_errno(), "cannot drop a capability")


def test_no_permission_on_out_is_one_line_before_planning(tmp_path: Path) -> None:
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    theirs.chmod(0o500)
    done = subprocess.run(
        [sys.executable, "-m", "knotloom", "plan", "3_1", "--out", str(theirs / "p")],
        capture_output=True,
        text=True,
        preexec_fn=_without_root_rights if os.geteuid() == 0 else None,
    )
    theirs.chmod(0o700)
    assert done.returncode == 2 and not done.stdout, done.stderr
    assert done.stderr.splitlines() == [
        f"knotloom: error: {theirs / 'p'} cannot be written: Permission denied"
    ]
    assert not any(theirs.iterdir())


def test_a_full_disk_is_one_line_before_planning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = os.statvfs

    class Full:
        def __init__(self, path: str) -> None:
            self.f_frsize, self.f_bavail = real(path).f_frsize, 3

    monkeypatch.setattr(unit.os, "statvfs", Full)
    err = one_line(*run(capsys, "plan", "3_1", "--out", str(tmp_path / "p")))
    assert "no space left" in err and not (tmp_path / "p").exists()
    err = one_line(*run(capsys, "census", "--out", str(tmp_path / "rows.csv")))
    assert "no space left" in err


def test_a_full_disk_during_the_write_leaves_the_old_plan_intact(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    disk = tmp_path / "disk"
    with mounted(disk, "size=2m"):  # room for an SVG plan, not for every picture
        assert run(capsys, "plan", "4_1", "--out", str(disk / "p"))[0] == 0
        before = contents(disk / "p")
        err = one_line(*run(capsys, "plan", "3_1", "--out", str(disk / "p"), "--pictures", "all"))
        assert "No space left on device" in err and "left as it was" in err
        assert contents(disk / "p") == before
        assert sorted(p.name for p in disk.iterdir()) == ["p"], "nothing half-written left"


def test_a_full_disk_during_the_write_is_one_line_wherever_it_fills(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from knotloom import output

    assert run(capsys, "plan", "4_1", "--out", str(tmp_path / "p"))[0] == 0
    before = contents(tmp_path / "p")

    def full(*_: object, **__: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(output, "write_steps", full)
    err = one_line(*run(capsys, "plan", "3_1", "--out", str(tmp_path / "p")))
    assert "No space left on device" in err
    assert contents(tmp_path / "p") == before and sorted(os.listdir(tmp_path)) == ["p"]


def test_a_full_disk_for_the_census_table_keeps_its_parts(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from knotloom import files

    real = files.atomic_path

    @contextlib.contextmanager
    def full(path: Path) -> Iterator[Path]:
        if Path(path).suffix == ".csv":
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        with real(path) as tmp:
            yield tmp

    monkeypatch.setattr(files, "atomic_path", full)
    out = tmp_path / "rows.csv"
    err = one_line(*run(capsys, "census", "--max-crossings", "5", "--out", str(out)))
    assert "No space left on device" in err and "rows.csv.parts" in err
    assert not out.exists() and (tmp_path / "rows.csv.parts").is_dir()


# --- the lock


@contextlib.contextmanager
def _held_elsewhere(directory: Path) -> Iterator[subprocess.Popen[str]]:
    """``directory``'s lock, held by another process for the block."""
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, pathlib; from knotloom.directory import locked\n"
         "with locked(pathlib.Path(sys.argv[1])):\n print('held', flush=True); sys.stdin.read()",
         str(directory)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        yield holder
    finally:
        holder.communicate("")


def test_a_second_plan_into_the_same_out_is_refused_in_one_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    with _held_elsewhere(out) as holder:
        err = one_line(*run(capsys, "plan", "3_1", "--out", str(out)))
        assert f"being written by another knotloom run (process {holder.pid})" in err
    assert json.loads((out / "plan.json").read_text())["knot"] == "4_1"
    assert run(capsys, "plan", "3_1", "--out", str(out))[0] == 0, "free once it is released"
    assert sorted(os.listdir(tmp_path)) == ["p"], "the lock file goes with the lock"


@pytest.mark.parametrize("command", [["simulate"], ["trajectory", "--robot", "scara"]])
def test_simulate_and_trajectory_hold_the_lock_for_their_whole_run(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, command: list[str]
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "3_1", "--out", str(out), "--pictures", "none")[0] == 0
    before = sorted(os.listdir(out))
    with _held_elsewhere(out):  # a plan being swapped in: no run may read or write beneath it
        err = one_line(*run(capsys, command[0], str(out), *command[1:]))
        assert "being written by another knotloom run" in err
    assert sorted(os.listdir(out)) == before


def test_the_lock_is_reentrant_within_one_run(tmp_path: Path) -> None:
    with locked(tmp_path / "p"), replacing(tmp_path / "p") as staged:
        (staged / "a.txt").write_text("a")
    assert listed(tmp_path / "p") == ["a.txt"]


# --- stray files of a killed run


def test_strays_of_a_killed_run_are_cleaned_on_the_next_run(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    (tmp_path / ".p.knotloom-tmp-abc12345").mkdir()
    (tmp_path / ".p.knotloom-tmp-abc12345" / "plan.json").write_text("{}")
    (tmp_path / ".p.knotloom-lock").write_text("12345")
    (out / "steps" / ".01-layout.svg.k2j4_x9q.tmp").write_text("<svg")
    (out / ".plan.json.abcdefgh.tmp").write_text("{")
    (out / ".knotloom-tmp-zzzzzzzz").mkdir()
    (tmp_path / ".other.knotloom-tmp-abc12345").mkdir()  # another directory's: not ours to take
    assert run(capsys, "plan", "3_1", "--out", str(out))[0] == 0
    assert sorted(os.listdir(tmp_path)) == [".other.knotloom-tmp-abc12345", "p"]
    assert not [p for p in out.rglob(".*")], "no temporary file left inside"


def test_a_plan_moved_aside_by_a_killed_swap_is_put_back(tmp_path: Path) -> None:
    out = tmp_path / "p"
    with replacing(out) as staged:
        (staged / "plan.json").write_text("old")
    out.rename(tmp_path / ".p.knotloom-old-12345678")  # killed between the two renames
    with locked(out):
        assert (out / "plan.json").read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["p"]


# --- what is replaced, what is kept


def test_a_replan_drops_the_old_plans_simulation_results(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    (out / "sim-tie.json").write_text("{}")
    (out / "frames-tie").mkdir()
    (out / "frames-tie" / "000.png").write_bytes(b"png")
    record(out, [out / "sim-tie.json", out / "frames-tie"])
    assert not foreign(out)
    assert run(capsys, "plan", "3_1", "--out", str(out))[0] == 0
    assert not (out / "sim-tie.json").exists() and not (out / "frames-tie").exists()


def test_the_users_files_in_a_plan_directory_are_kept(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    (out / "notes.txt").write_text("mine")
    (out / "steps" / "my-sketch.svg").write_text("<svg/>")
    (out / "photos").mkdir()
    (out / "photos" / "a.jpg").write_bytes(b"jpg")
    assert set(foreign(out)) == {"notes.txt", "steps/my-sketch.svg", "photos/"}
    assert run(capsys, "plan", "3_1", "--out", str(out))[0] == 0
    assert (out / "notes.txt").read_text() == "mine"
    assert (out / "steps" / "my-sketch.svg").exists() and (out / "photos" / "a.jpg").exists()
    assert json.loads((out / "plan.json").read_text())["knot"] == "3_1"
    assert not {"notes.txt", "photos", "steps/my-sketch.svg"} & set(listed(out))


def test_a_file_added_while_planning_is_kept(tmp_path: Path) -> None:
    out = tmp_path / "p"
    with replacing(out) as staged:
        (staged / "plan.json").write_text("old")
    with replacing(out) as staged:
        (out / "notes.txt").write_text("mine")  # after the directory was judged knotloom's
        (staged / "plan.json").write_text("new")
    assert (out / "notes.txt").read_text() == "mine" and (out / "plan.json").read_text() == "new"


def test_a_manifest_naming_files_outside_is_not_followed(tmp_path: Path) -> None:
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    out = tmp_path / "p"
    out.mkdir()
    (out / "mine.txt").write_text("the user's")  # written in place, beside the user's file
    names = ["..", ".", "../victim.txt", str(victim), "", "/"]
    (out / MANIFEST).write_text(json.dumps({"files": names}))
    with replacing(out) as staged:
        (staged / "plan.json").write_text("{}")
    assert victim.read_text() == "keep" and (out / "mine.txt").exists()
    assert listed(out) == ["plan.json"]


def test_the_directory_keeps_its_permissions_and_the_swap_is_atomic(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    out.chmod(0o750)
    inode = out.stat().st_ino
    assert run(capsys, "plan", "3_1", "--out", str(out))[0] == 0
    assert out.stat().st_mode & 0o777 == 0o750
    assert out.stat().st_ino != inode, "a new directory swapped in, not files renamed one by one"


def test_the_current_directory_is_written_in_place(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "p"
    assert run(capsys, "plan", "4_1", "--out", str(out))[0] == 0
    monkeypatch.chdir(out)
    assert run(capsys, "plan", "3_1", "--out", ".")[0] == 0
    assert json.loads(Path("plan.json").read_text())["knot"] == "3_1", "the shell's . is the plan"


def test_a_run_that_fails_leaves_no_directory_it_made(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError), claim(tmp_path / "new" / "p"):
        raise RuntimeError("the planner failed")
    assert os.listdir(tmp_path / "new") == []


# --- the kill test


def _plans(tmp_path: Path) -> dict[str, dict[str, bytes]]:
    refs = {}
    for knot in ("3_1", "4_1"):
        assert (
            main(["plan", knot, "--out", str(tmp_path / f"ref-{knot}"), "--pictures", "svg"]) == 0
        )
        refs[knot] = contents(tmp_path / f"ref-{knot}")
    return refs


def _which_plan(out: Path, refs: dict[str, dict[str, bytes]]) -> str:
    """The knot whose complete plan ``out`` holds, every file naming it."""
    knot = json.loads((out / "plan.json").read_text())["knot"]
    found = contents(out)
    assert json.loads(found["untangle.json"])["start_knot"] == knot
    assert f"<title>{knot}</title>".encode() in found["layout.svg"]
    assert sorted(found) == sorted([*listed(out), MANIFEST])
    assert found == refs[knot], f"a mix of {knot}'s plan and another's"
    return knot


def _staging(parent: Path) -> bool:
    return any(n.startswith(".p.knotloom-tmp-") for n in os.listdir(parent))


def _started(argv: list[str], parent: Path) -> tuple[subprocess.Popen[bytes], float]:
    """A plan run, and when it began writing (seconds after it started; its end
    if it never staged anything)."""
    start = time.monotonic()
    plan = subprocess.Popen(argv, stdout=subprocess.DEVNULL)
    while not _staging(parent) and plan.poll() is None:
        time.sleep(0.001)
    return plan, time.monotonic() - start


def _kill_test(tmp_path: Path, kills: int, seed: int) -> list[str]:
    """Plan 3_1 and 4_1 by turns into one directory, each run killed: every
    other one at a random moment of the whole run, the rest at a random
    moment of its writing (the moments that could leave a mix)."""
    refs = _plans(tmp_path)
    out = tmp_path / "p"
    assert main(["plan", "4_1", "--out", str(out), "--pictures", "svg"]) == 0
    rng = random.Random(seed)
    argv = [sys.executable, "-m", "knotloom", "plan", "", "--out", str(out), "--pictures", "svg"]
    plan, writing = _started([*argv[:4], "3_1", *argv[5:]], tmp_path)
    start = time.monotonic() - writing
    assert plan.wait() == 0
    took = time.monotonic() - start
    now, seen = "3_1", []
    for k in range(kills):
        other = "4_1" if now == "3_1" else "3_1"
        if k % 2:
            plan, _ = _started([*argv[:4], other, *argv[5:]], tmp_path)
            time.sleep(rng.uniform(0, took - writing))
        else:
            plan = subprocess.Popen([*argv[:4], other, *argv[5:]], stdout=subprocess.DEVNULL)
            time.sleep(rng.uniform(0, took))
        plan.send_signal(signal.SIGKILL)
        plan.wait()
        seen.append("while writing" if _staging(tmp_path) else "before or after")
        now = _which_plan(out, refs)
    assert main(["plan", "3_1", "--out", str(out), "--pictures", "svg"]) == 0
    assert _which_plan(out, refs) == "3_1"
    assert not [n for n in os.listdir(tmp_path) if n.startswith(".")], "strays cleaned"
    return seen


def test_a_plan_killed_at_random_moments_50_times_leaves_one_complete_plan(
    tmp_path: Path,
) -> None:
    # 17 s on 2 idle cores, 41 s at a load of 8: under the minute a default test may take
    seen = _kill_test(tmp_path, kills=50, seed=2026)
    assert seen.count("while writing") >= 5, "the kills came where they prove something"


def test_without_an_atomic_exchange_two_renames_swap_the_plan(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def unsupported(a: Path, b: Path) -> None:
        raise OSError(errno.EINVAL, "not on this file system")

    monkeypatch.setattr(unit, "_exchange", unsupported)
    out = tmp_path / "p"
    refs = _plans(tmp_path)
    assert run(capsys, "plan", "4_1", "--out", str(out), "--pictures", "svg")[0] == 0
    inode = out.stat().st_ino
    assert run(capsys, "plan", "3_1", "--out", str(out), "--pictures", "svg")[0] == 0
    assert _which_plan(out, refs) == "3_1" and out.stat().st_ino != inode
    assert sorted(n for n in os.listdir(tmp_path) if n.startswith(".")) == []
