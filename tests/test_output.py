"""``simulate --render``'s frames folder is handled as the plan directory is:
knotloom replaces only what its manifest lists, refuses a folder it did not
make or one holding the user's files (one line, exit 2, before the run), and
never deletes a file it did not write (issue 14).

The run itself is a real simulation of the trefoil made once; the frames are
fed by a stand-in for the simulator, so no test here needs a GPU or EGL.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import knotloom.sim as sim
from knotloom.cli import main
from knotloom.errors import RenderError
from knotloom.output import MANIFEST
from knotloom.sim import Simulation


@pytest.fixture(scope="module")
def tied(plan_dir: Callable[..., Path]) -> tuple[Path, Simulation]:
    d = plan_dir("3_1")
    plan_json = json.loads((d / "plan.json").read_text())
    return d, sim.simulate(sim.scene(plan_json))


@pytest.fixture
def run(
    tmp_path: Path, tied: tuple[Path, Simulation], monkeypatch: pytest.MonkeyPatch
) -> Iterator[Callable[..., int]]:
    """``run(frames=3, during=None)``: ``knotloom simulate DIR --render`` on a
    copy of the trefoil's plan in ``tmp_path/plan``, whose simulator sends
    ``frames`` frames and calls ``during()`` midway."""
    d = tmp_path / "plan"
    d.mkdir()
    for name in ("plan.json", "untangle.json"):
        (d / name).write_text((tied[0] / name).read_text())
    calls: list[int] = []

    def make(frames: int = 3, during: Callable[[], None] | None = None) -> int:
        def fake(s: Any, *, on_frame: Any = None, **_: Any) -> Simulation:
            calls.append(1)
            for k in range(frames):
                on_frame(float(k), np.full((8, 8, 3), k, dtype=np.uint8))
                if during is not None and k == frames // 2:
                    during()
            return tied[1]

        monkeypatch.setattr(sim, "simulate", fake)
        return main(["simulate", str(d), "--render"])

    make.dir = d  # type: ignore[attr-defined]
    make.calls = calls  # type: ignore[attr-defined]
    yield make


def _one_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("knotloom: error:"), err
    return err


def _temporary(d: Path) -> list[str]:
    return [p.name for p in d.iterdir() if p.name.startswith(".frames")]


def _frames(d: Path) -> list[str]:
    return sorted(p.name for p in (d / "frames-tie").iterdir())


def test_frames_are_written_with_their_own_manifest(run: Any) -> None:
    assert run(frames=3) == 0
    assert _frames(run.dir) == ["0000.png", "0001.png", "0002.png", MANIFEST]
    listed = json.loads((run.dir / "frames-tie" / MANIFEST).read_text())["files"]
    assert listed == ["0000.png", "0001.png", "0002.png"]
    assert (run.dir / "sim-tie.gif").read_bytes()[:3] == b"GIF"
    assert _temporary(run.dir) == []


def test_frames_are_replaced_only_where_the_manifest_lists_them(run: Any) -> None:
    assert run(frames=5) == 0
    assert run(frames=2) == 0  # the old run's 0002..0004 were knotloom's: they go
    assert _frames(run.dir) == ["0000.png", "0001.png", MANIFEST]
    assert _temporary(run.dir) == []


def test_frames_folder_holding_the_users_files_is_refused_before_the_run(
    run: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run(frames=2) == 0
    capsys.readouterr()
    (run.dir / "frames-tie" / "notes.txt").write_text("mine")
    (run.dir / "frames-tie" / "0007.png").write_bytes(b"mine too")  # named like a frame
    before = len(run.calls)
    assert run(frames=3) == 2
    err = _one_line(capsys)
    assert "0007.png, notes.txt" in err and "did not write" in err
    assert len(run.calls) == before  # refused before any simulation
    assert (run.dir / "frames-tie" / "notes.txt").read_text() == "mine"
    assert _frames(run.dir) == ["0000.png", "0001.png", "0007.png", MANIFEST, "notes.txt"]


def test_frames_folder_knotloom_did_not_make_is_refused_before_the_run(
    run: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    (run.dir / "frames-tie").mkdir()
    (run.dir / "frames-tie" / "0000.png").write_bytes(b"the user's picture")
    assert run() == 2
    assert "did not make" in _one_line(capsys)
    assert run.calls == [] and not list(run.dir.glob("sim-*"))
    assert (run.dir / "frames-tie" / "0000.png").read_bytes() == b"the user's picture"


def test_an_empty_frames_folder_is_used(run: Any) -> None:
    (run.dir / "frames-tie").mkdir()
    assert run(frames=1) == 0
    assert _frames(run.dir) == ["0000.png", MANIFEST]


@pytest.mark.parametrize("kind", ["symlink", "file", "dangling symlink"])
def test_frames_path_that_is_a_symlink_or_a_plain_file_is_refused_before_the_run(
    run: Any, capsys: pytest.CaptureFixture[str], tmp_path: Path, kind: str
) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "keep.png").write_bytes(b"keep")
    path = run.dir / "frames-tie"
    if kind == "file":
        path.write_text("a file of the user's")
    else:
        path.symlink_to(elsewhere if kind == "symlink" else tmp_path / "nowhere")
    assert run() == 2
    _one_line(capsys)
    assert run.calls == [] and not list(run.dir.glob("sim-*")) and _temporary(run.dir) == []
    assert (elsewhere / "keep.png").read_bytes() == b"keep"
    assert path.is_symlink() or path.read_text() == "a file of the user's"


def test_a_file_put_in_the_frames_folder_during_the_run_is_kept(
    run: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run(frames=2) == 0
    capsys.readouterr()
    users = run.dir / "frames-tie" / "added.txt"
    assert run(frames=4, during=lambda: users.write_text("added meanwhile")) == 2
    assert "added.txt" in _one_line(capsys)
    assert users.read_text() == "added meanwhile"
    assert _frames(run.dir) == ["0000.png", "0001.png", "added.txt", MANIFEST]
    assert _temporary(run.dir) == []  # the new frames are discarded, not left behind


def test_no_frames_temp_folder_is_left_behind_on_error(
    run: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    def fail() -> None:
        raise RenderError("offscreen rendering failed (a test)")

    assert run(frames=3, during=fail) == 2
    _one_line(capsys)
    assert _temporary(run.dir) == [] and not (run.dir / "frames-tie").exists()


def test_frames_of_an_older_knotloom_are_replaced(run: Any) -> None:
    # before frames folders had a manifest, DIR's listed the folder itself
    old = run.dir / "frames-tie"
    old.mkdir()
    for k in range(4):
        (old / f"{k:04d}.png").write_bytes(b"old frame")
    (run.dir / MANIFEST).write_text(
        json.dumps({"schema": "knotloom.files/1", "files": ["frames-tie"]})
    )
    assert run(frames=1) == 0
    assert _frames(run.dir) == ["0000.png", MANIFEST]
    assert (old / "0000.png").read_bytes() != b"old frame"
