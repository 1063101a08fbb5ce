"""Where the weaving sequences lie on the string: the pieces a straight line needs."""

from __future__ import annotations

from knotloom.knots.weave import Weave, weave

__all__ = ["line_start", "removal_positions", "straight_pieces", "toward_tip"]


def straight_pieces(w: Weave, sequence: int, upto: int | None = None) -> set[int]:
    """Pieces that must not bend for sequence ``sequence`` (0 the first) to be one line.

    The string runs from S1 to the tip at the code's right end. The pieces
    between consecutive crossings of the sequence, and for the first sequence
    those on to the tip; ``upto`` keeps only its first crossings.
    """
    last = removal_positions(w)
    crossings = w.weaving_sequences[sequence][:upto]
    positions = [last[c] for c in crossings]
    stop = len(w.code.labels) if sequence == 0 else max(positions)
    return set(range(min(positions) + 1, stop + 1))


def removal_positions(w: Weave) -> dict[int, int]:
    """Where each crossing is removed: its last passage (the tip is on the right)."""
    return {label: p for p, label in enumerate(w.code.labels)}


def toward_tip(w: Weave) -> Weave:
    """The same weave with the string listed from the fixed end to the tip.

    Removing from the left end means the tip is the code's first passage:
    list the code backwards (labels and crossing signs are unchanged).
    """
    if w.end == "right":
        return w
    code = w.code
    reverse = type(code)(
        code.labels[::-1],
        code.over[::-1],
        code.user_labels,
        code.handedness,
        code.name,
        code.notation,
    )
    flipped = weave(reverse, "right")
    assert (flipped.removed, flipped.removed_over) == (w.removed, w.removed_over)
    return flipped


def line_start(w: Weave, passage_index: tuple[int, ...], crossings: tuple[int, ...]) -> int:
    return passage_index[removal_positions(w)[crossings[-1]]]
