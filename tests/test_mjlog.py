"""MuJoCo's warnings stay out of the current directory (issue 14, stray log)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mujoco
import pytest

from knotloom import plan, read_knot
from knotloom.mjlog import KEPT, mujoco_warnings
from knotloom.sim import scene, simulate

BALL = "<mujoco><worldbody><body><freejoint/><geom size='.1'/></body></worldbody></mujoco>"


def _warn(time_s: float = 0.0) -> None:
    """One MuJoCo warning: a NaN position at a step (at ``time_s``, which it says)."""
    m = mujoco.MjModel.from_xml_string(BALL)
    d = mujoco.MjData(m)
    d.time = time_s
    d.qpos[0] = float("nan")
    mujoco.mj_step(m, d)


def test_mujoco_warnings_are_kept_and_the_handler_before_put_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    outer: list[str] = []
    mujoco.set_mju_user_warning(outer.append)
    try:
        with mujoco_warnings() as said:
            for _ in range(3):
                _warn()
        assert list(said.values()) == [3] and "QPOS" in next(iter(said))
        assert outer == []
        _warn()
        assert len(outer) == 1  # the handler before is back
    finally:
        mujoco.set_mju_user_warning(None)
    assert list(tmp_path.iterdir()) == []


def test_mujoco_warnings_keep_at_most_so_many_messages() -> None:
    with mujoco_warnings() as said:
        for k in range(KEPT + 5):
            _warn(float(k))
    assert len(said) == KEPT and all(n == 1 for n in said.values())


def test_mujoco_log_is_not_written_in_the_cwd(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    s = scene(plan(read_knot("3_1")).to_json())
    xml = s.xml.replace('gravity="0 0 -9.81"', 'gravity="0 0 -1e30"')  # unstable at once
    r = simulate(dataclasses.replace(s, xml=xml, moves=s.moves[:1]))
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT
    assert any(e.startswith("MuJoCo warned") and "QACC" in e for e in r.events)
