from __future__ import annotations

import pytest

from knotloom import Code, KnotInputError
from knotloom.knots.code import canonical, same_diagram


def test_relabels_in_order_of_first_appearance() -> None:
    code = Code.from_entries([(5, True), (2, False), (5, False), (2, True)])
    assert code.labels == (1, 2, 1, 2)
    assert code.user_labels == ("5", "2")
    assert code.user(1) == "5"


def test_rotation_keeps_labels_and_wraps() -> None:
    code = Code.from_entries([(1, True), (2, False), (3, True), (1, False), (2, True), (3, False)])
    assert code.rotated(2).labels == (3, 1, 2, 3, 1, 2)
    assert code.rotated(8) == code.rotated(2)
    assert canonical(code.rotated(2))[0] == (1, True)


@pytest.mark.parametrize(
    ("entries", "message"),
    [
        ([], "empty code"),
        ([(1, True), (2, False), (1, False)], "crossing 2 appears once"),
        ([(1, True), (1, False), (1, True), (2, False), (2, True)], "appears 3 times"),
        ([(1, True), (1, True)], "over both times"),
        ([(1, False), (1, False)], "under both times"),
    ],
)
def test_rejects_malformed_codes(entries: list[tuple[int, bool]], message: str) -> None:
    with pytest.raises(KnotInputError, match=message):
        Code.from_entries(entries)


def test_rejects_inconsistent_values() -> None:
    with pytest.raises(KnotInputError):
        Code(labels=(1, 3), over=(True, False), user_labels=("1",))
    with pytest.raises(KnotInputError, match="handedness"):
        Code(labels=(1, 1), over=(True, False), user_labels=("1",), handedness=(2,))


def test_same_diagram_distinguishes_rotation_and_mirror() -> None:
    # 6_2 as KnotInfo writes it: its mirror is no rotation of it
    signs = [1, -2, 3, -4, 5, -6, 2, -1, 6, -3, 4, -5]
    a = Code.from_entries([(abs(x), x > 0) for x in signs])
    mirror = Code.from_entries([(x, not o) for x, o in a.entries()])
    assert same_diagram(a, a.rotated(3))
    assert not same_diagram(a, a.rotated(3), rotations=False)
    assert not same_diagram(a, mirror)
    assert same_diagram(a, mirror, mirror=True)
