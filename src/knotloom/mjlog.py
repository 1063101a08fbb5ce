"""MuJoCo's warnings kept in the process, out of the user's directories.

Left alone, MuJoCo prints each warning and appends it to ``MUJOCO_LOG.TXT``
in the current directory: outside any directory knotloom was asked to write.
While :func:`mujoco_warnings` is in force its own handler takes them instead,
counting each message in the :class:`~collections.Counter` it yields (a run
records them among its events, in ``DIR``).
The handler is global to the process, so the one before is put back after.
MuJoCo is imported only when the block is entered.

>>> import mujoco
>>> with mujoco_warnings() as said:
...     m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><freejoint/>"
...                                        "<geom size='.1'/></body></worldbody></mujoco>")
...     d = mujoco.MjData(m)
...     d.qpos[0] = float("nan")
...     mujoco.mj_step(m, d)
>>> said
Counter({'Nan, Inf or huge value in QPOS at DOF 0. The simulation is unstable. Time = 0.0000.': 1})
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["KEPT", "mujoco_warnings"]

KEPT = 20  # different messages kept; an unstable run repeats the same few every step


@contextmanager
def mujoco_warnings() -> Iterator[Counter[str]]:
    """MuJoCo's warnings while the block runs, each message counted in the
    Counter it yields (at most :data:`KEPT` messages), and nowhere else.
    Usable as a decorator too, to silence them."""
    import mujoco

    said: Counter[str] = Counter()

    def keep(message: str) -> None:
        if message in said or len(said) < KEPT:
            said[message] += 1

    before = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(keep)
    try:
        yield said
    finally:
        mujoco.set_mju_user_warning(before)
