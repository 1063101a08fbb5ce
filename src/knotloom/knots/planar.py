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

from knotloom.knots.code import Code

__all__ = ["planar"]


def planar(code: Code) -> bool:
    """True when the closed curve of ``code`` (its signs ignored) can be drawn
    in the plane with a transverse crossing at each of its crossings only."""
    labels = code.labels
    n = len(labels)
    k = n // 2
    first = [-1] * (k + 1)
    second = [-1] * (k + 1)
    for p, label in enumerate(labels):
        if first[label] < 0:
            first[label] = p
        else:
            second[label] = p
    # 1. evenness; then per crossing its passage the trail arrives at twice (odd)
    # and the one it leaves twice from (even)
    arrive = [0] * (k + 1)
    depart = [0] * (k + 1)
    for j in range(1, k + 1):
        a, b = first[j], second[j]
        if (b - a) % 2 == 0:
            return False
        arrive[j], depart[j] = (a, b) if a % 2 else (b, a)
    # Piece i runs from passage i to passage i + 1 (mod n); the trail walks it
    # forwards when i is even. At the odd passage q it arrives along pieces q - 1
    # (forwards) and q (backwards); at the even passage p it leaves along pieces
    # p (forwards) and p - 1 (backwards). Pairing A: q-1 -> p, q -> p-1.
    nxt = [0] * n
    for j in range(1, k + 1):
        q, p = arrive[j], depart[j]
        nxt[(q - 1) % n] = p
        nxt[q] = (p - 1) % n
    # 2. cycles of the pairing, joined into one trail
    cycle = [-1] * n
    count = 0
    for start in range(n):
        if cycle[start] < 0:
            i = start
            while cycle[i] < 0:
                cycle[i] = count
                i = nxt[i]
            count += 1
    if count > 1:
        parent = list(range(count))

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        for j in range(1, k + 1):
            q, p = arrive[j], depart[j]
            a, b = find(cycle[(q - 1) % n]), find(cycle[q])
            if a != b:
                parent[a] = b
                nxt[(q - 1) % n] = (p - 1) % n  # pairing B at this crossing
                nxt[q] = p
        # the curve is connected, so the joins leave one trail
    # 3. the trail's visits: crossing j is visited when the trail arrives at q
    where = [-1] * (k + 1)  # first visit's step, then -2 once both are seen
    chords: list[tuple[int, int]] = [(0, 0)] * (k + 1)
    arrives_at = [0] * n  # the passage each piece, walked the trail's way, arrives at
    for i in range(n):
        arrives_at[i] = (i + 1) % n if i % 2 == 0 else i
    i = 0
    for step in range(n):
        j = labels[arrives_at[i]]
        if where[j] < 0:
            where[j] = step
        else:
            chords[j] = (where[j], step)
        i = nxt[i]
    if i != 0:
        raise AssertionError("the joined trail is not one closed trail")
    return _two_sides(chords[1:], n)


def _two_sides(chords: list[tuple[int, int]], n: int) -> bool:
    """Whether chords ``(opens, closes)`` on positions 0..n-1 split into two
    sets of pairwise non-interlacing chords.

    Sweeping the positions, the chords still open form a stack in the order
    they opened; closing chord c interlaces exactly those above it, which must
    all take the other colour, so they merge into one block of one colour. A
    block with a chord above c in it has c's own colour: no two-colouring.
    """
    m = len(chords)
    at = [-1] * n  # position -> chord closing there, or chord opening there (~chord)
    for c, (a, b) in enumerate(chords):
        at[a], at[b] = ~c, c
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
    for pos in range(n):
        c = at[pos]
        if c < 0:  # opens
            c = ~c
            down[c], up[c] = top, -1
            if top >= 0:
                up[top] = c
            top = c
            blocks.append(c)
            continue
        mine = block_of(c)
        above = up[c]
        if above >= 0 and block_of(above) == mine:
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
        if below < 0 or block_of(below) != mine:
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
