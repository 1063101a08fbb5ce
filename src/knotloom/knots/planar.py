"""Is a closed Gauss code a planar curve? A linear-time test, without a graph.

A closed curve in the plane, touched at each crossing by a closed trail that
*turns* there instead of going straight (an A-trail), is a circle whose
self-touchings are chords drawn inside or outside it; chords on one side do not
interlace. Conversely such a chord drawing is a planar curve. So the code is
planar exactly when some A-trail through every crossing is one closed trail
whose chords can be split into two non-interlacing sides (Dehn's criterion):

1. Gauss's evenness: the two passages of each crossing are an odd distance
   apart. Then a trail that walks the pieces of the code alternately forwards
   and backwards arrives twice at one passage of each crossing and leaves
   twice from the other: at every crossing it turns (the straight way pairs
   the two ends of one passage) and either pairing of arrivals with
   departures is an A-trail.
2. Pair them one way everywhere; the trail falls into closed cycles. Where two
   different cycles meet at a crossing, the other pairing joins them; a
   spanning forest of these joins (union-find) leaves one trail.
3. Walk the trail; each crossing is visited twice, a chord. Two-colour the
   chords so that no two of one colour interlace: a sweep with a stack of
   blocks of chords forced to one colour, and union-find with parity.

Each step is linear (up to the inverse Ackermann function), where the planarity
test of the crossing-wheel graph that :func:`~knotloom.knots.diagram.realise`
runs to find a rotation took over a minute on 10^4 crossings.

>>> from knotloom.knots.notation import read_knot
>>> planar(read_knot("1+ 2- 3+ 1- 2+ 3-")), planar(read_knot("1+ 2- 1- 2+"))
(True, False)
"""

from __future__ import annotations

import numpy as np

from knotloom.knots.code import Code

__all__ = ["planar"]


def planar(code: Code) -> bool:
    """True when the closed curve of ``code`` (its signs ignored) can be drawn
    in the plane with a transverse crossing at each of its crossings only."""
    labels = code.label_array
    n = len(labels)
    by_label = np.argsort(labels, kind="stable")  # label j's passages at 2j - 2, 2j - 1
    first, second = by_label[0::2], by_label[1::2]
    # 1. evenness; then per crossing its passage the trail arrives at twice (odd)
    # and the one it leaves twice from (even)
    if ((second - first) % 2 == 0).any():
        return False
    odd = first % 2 == 1
    arrive = np.where(odd, first, second)
    depart = np.where(odd, second, first)
    # Piece i runs from passage i to passage i + 1 (mod n); the trail walks it
    # forwards when i is even. At the odd passage q it arrives along pieces q - 1
    # (forwards) and q (backwards); at the even passage p it leaves along pieces
    # p (forwards) and p - 1 (backwards). Pairing A: q-1 -> p, q -> p-1.
    after = np.empty(n, dtype=np.int64)
    after[(arrive - 1) % n] = depart
    after[arrive] = (depart - 1) % n
    # 2. cycles of the pairing, joined into one trail: where two cycles meet at
    # a crossing, pairing B there joins them, along a spanning forest
    nxt = after.tolist()
    cycle_of = [-1] * n
    count = 0
    for start in range(n):
        if cycle_of[start] < 0:
            i = start
            while cycle_of[i] < 0:
                cycle_of[i] = count
                i = nxt[i]
            count += 1
    if count > 1:
        parent = list(range(count))

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        cycle = np.array(cycle_of)
        before = (arrive - 1) % n
        meets = np.flatnonzero(cycle[before] != cycle[arrive])  # only these can join two
        sides = zip(cycle[before[meets]].tolist(), cycle[arrive[meets]].tolist(), strict=True)
        joins = count - 1
        for j, (a, b) in zip(meets.tolist(), sides, strict=True):
            a, b = find(a), find(b)
            if a != b:
                parent[a] = b
                q, p = int(arrive[j]), int(depart[j])
                nxt[(q - 1) % n], nxt[q] = (p - 1) % n, p  # pairing B at this crossing
                joins -= 1
                if not joins:
                    break
        # the curve is connected, so the joins leave one trail
    # 3. the trail's pieces in order; crossing j is visited when the trail
    # arrives at its passage q, and its two visits are a chord
    walk = [0] * n
    i = 0
    for step in range(n):
        walk[step] = i
        i = nxt[i]
    if i != 0:
        raise AssertionError("the joined trail is not one closed trail")
    pieces = np.array(walk)
    reached = np.where(pieces % 2 == 0, (pieces + 1) % n, pieces)  # the passage it arrives at
    visits = np.argsort(labels[reached], kind="stable")  # steps, two per crossing in order
    opens, closes = _without_twins(visits[0::2], visits[1::2])
    return _two_sides(opens.tolist(), closes.tolist(), 2 * len(opens))


def _without_twins(opens: np.ndarray, closes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The chords that decide :func:`_two_sides`, renumbered in order.

    A chord with a twin nested just inside it (both ends adjacent, as a twist
    region draws them) interlaces exactly the chords its twin does and not the
    twin, so it can take the twin's colour; a chord with adjacent ends
    interlaces none. Dropping both, a round at array speed, repeats until none
    is left: T(2, k) keeps 2 of its k chords.
    """
    for _ in range(8):  # one round takes a whole nest; later rounds find little
        m = len(opens)
        if m == 0:
            break
        chord = np.arange(m)
        owner = np.empty(2 * m, dtype=np.int64)
        owner[opens], owner[closes] = chord, chord
        inner = owner[np.minimum(opens + 1, 2 * m - 1)]
        twin = (opens[inner] == opens + 1) & (closes[inner] == closes - 1)
        keep = ~twin & (closes != opens + 1)
        if keep.all():
            break
        opens, closes = opens[keep], closes[keep]
        kept = np.sort(np.concatenate((opens, closes)))
        opens, closes = np.searchsorted(kept, opens), np.searchsorted(kept, closes)
    return opens, closes


def _two_sides(opens: list[int], closes: list[int], n: int) -> bool:
    """Whether chords from ``opens[c]`` to ``closes[c]`` (the later) on
    positions 0..n-1 split into two sets of pairwise non-interlacing chords.

    Sweeping the positions, the chords still open form a stack in the order
    they opened; closing chord c interlaces exactly those above it, which must
    all take the other colour, so they merge into one block of one colour. A
    block with a chord above c in it has c's own colour: no two-colouring.
    """
    m = len(opens)
    chord = np.arange(m)
    spots = np.full(n, -1, dtype=np.int64)
    spots[opens], spots[closes] = ~chord, chord
    at = spots.tolist()  # position -> chord closing there, or chord opening there (~chord)
    colour = list(range(m))  # union-find over chords with parity to the parent
    parity = [0] * m

    def root(x: int) -> tuple[int, int]:
        par = 0
        path = []
        while colour[x] != x:
            path.append(x)
            par ^= parity[x]
            x = colour[x]
        # compress: each node on the path points at the root, with its parity
        acc = par
        for y in path:
            py = parity[y]
            colour[y], parity[y] = x, acc
            acc ^= py
        return x, par

    def join(x: int, y: int, differ: int) -> bool:
        (rx, px), (ry, py) = root(x), root(y)
        if rx == ry:
            return px ^ py == differ
        colour[rx], parity[rx] = ry, px ^ py ^ differ
        return True

    block = list(range(m))  # union-find of blocks (a block is named by a chord)

    def block_of(x: int) -> int:
        while block[x] != x:
            block[x] = block[block[x]]
            x = block[x]
        return x

    up = [-1] * m  # the open chords as a doubly linked list in opening order
    down = [-1] * m
    top = -1
    blocks: list[int] = []  # the blocks of open chords, bottom to top
    for c in at:
        if c < 0:  # opens
            c = ~c
            down[c], up[c] = top, -1
            if top >= 0:
                up[top] = c
            top = c
            blocks.append(c)
            continue
        # block_of inlined where a chord names its own block, as most do
        mine = c if block[c] == c else block_of(c)
        above = up[c]
        if above >= 0 and (above if block[above] == above else block_of(above)) == mine:
            return False  # a chord above c shares its colour
        merged = -1
        while blocks[-1] != mine:
            b = blocks.pop()
            if merged >= 0:
                block[b] = merged
                if not join(b, merged, 0):
                    return False
            else:
                merged = b
        if merged >= 0 and not join(c, merged, 1):
            return False
        below = down[c]
        if below < 0 or (below if block[below] == below else block_of(below)) != mine:
            blocks.pop()  # c was its block's last open chord
        if merged >= 0:
            blocks.append(merged)
        # unlink c
        if below >= 0:
            up[below] = above
        if above >= 0:
            down[above] = below
        else:
            top = below
    return True
