"""The arms' verdict (:mod:`knotloom.sim.drive`): a string that passed into an arm."""

from __future__ import annotations

from knotloom.sim.drive import _through
from knotloom.sim.run import Contact


def _contact(other: str, depth_mm: float) -> Contact:
    return Contact("left/finger", other, 0.2, 1.0, "thread", depth_mm, 1.5, "weave")


def test_a_string_deeper_in_an_arm_than_its_radius_fails_the_run() -> None:
    said = _through([_contact("string", 1.0), _contact("string", 4.5)], radius_mm=2.0)
    assert said == (
        "the string passed into the arm's left/finger: 4.5 mm deep at t = 1.50 s during weave"
    )


def test_a_contact_within_the_radius_or_with_a_fixture_does_not() -> None:
    assert _through([_contact("string", 2.0), _contact("rod3", 9.0)], radius_mm=2.0) is None
    assert _through([], radius_mm=2.0) is None
