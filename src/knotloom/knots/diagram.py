"""The planar diagram of a string: crossings, c-paths, cells (paper §2).

A string of k crossings has n = 2k passages. Its *pieces* are numbered along
it: piece 0 runs from the fixed end S1 to passage 0, piece i from passage i-1
to passage i, and piece n from the last passage to the tip S2. Pieces 1..n-1
are the *c-paths*. Each piece has two *ends*, ``(piece, 0)`` where it starts
and ``(piece, 1)`` where it stops; passage p joins the ends ``(p, 1)`` (in)
and ``(p + 1, 0)`` (out).

A *realisation* fixes the cyclic order of the four ends at every crossing,
with each strand's two ends opposite, so that the map is planar. The faces of
that map are the *cells*; the *exterior cell* holds the tip (and S1 too when
the string was cut from a closed knot).

>>> from knotloom.knots.notation import read_knot
>>> d = realise(read_knot("1+ 2- 3+ 1- 2+ 3-"))
>>> len(d.cells), d.cells[d.exterior].label, d.exterior_crossings
(4, 'ext', (1, 3))
"""

from __future__ import annotations

import dataclasses
import string
from dataclasses import dataclass
from functools import cached_property
from itertools import pairwise, product
from typing import TYPE_CHECKING

from knotloom.errors import KnotInputError
from knotloom.knots.code import Code
from knotloom.knots.pd import CrossingEnds, PieceEnd, crossing_ends, passage_ends, pd_of
from knotloom.knots.planar import planar

if TYPE_CHECKING:
    import networkx as nx

__all__ = ["Cell", "Dart", "Diagram", "check_planar", "extreme_segments", "realise"]

Dart = tuple[int, bool]
"""A piece walked forwards (True, along the string) or backwards."""


@dataclass(frozen=True)
class Cell:
    """A face of the diagram: its boundary walk, with the face on the left."""

    label: str
    darts: tuple[Dart, ...]
    crossings: tuple[int, ...]  # corners, in boundary order (a crossing may repeat)

    @property
    def pieces(self) -> frozenset[int]:
        return frozenset(piece for piece, _ in self.darts)


@dataclass(frozen=True)
class Diagram:
    """A realised string diagram.

    ``rotation[j - 1]`` lists the four ends at crossing j counter-clockwise,
    starting from the end where the under-strand comes in. ``handedness`` is
    the realised sign of each crossing; ``closed`` says the string was cut from
    a closed knot (both ends in the exterior cell).
    """

    code: Code
    closed: bool
    rotation: tuple[CrossingEnds, ...]
    handedness: tuple[int, ...]
    cells: tuple[Cell, ...]
    exterior: int

    @property
    def passages(self) -> int:
        return len(self.code.labels)

    @property
    def cpaths(self) -> tuple[int, ...]:
        """The c-paths: pieces between two consecutive passages."""
        return tuple(range(1, self.passages))

    @property
    def exterior_cpaths(self) -> tuple[int, ...]:
        """C-paths on the boundary of the exterior cell."""
        outside = self.cells[self.exterior].pieces
        return tuple(p for p in self.cpaths if p in outside)

    @property
    def interior_cpaths(self) -> tuple[int, ...]:
        outside = self.cells[self.exterior].pieces
        return tuple(p for p in self.cpaths if p not in outside)

    @property
    def exterior_crossings(self) -> tuple[int, ...]:
        """Crossings where two consecutive exterior c-paths meet (paper §2)."""
        ext = set(self.exterior_cpaths)
        found = {
            self.code.labels[p] for p in range(1, self.passages - 1) if p in ext and p + 1 in ext
        }
        return tuple(sorted(found))

    @property
    def interior_crossings(self) -> tuple[int, ...]:
        ext = set(self.exterior_crossings)
        return tuple(j for j in range(1, self.code.crossings + 1) if j not in ext)

    def cells_of(self, piece: int) -> tuple[int, int]:
        """The cells on the left and on the right of a piece, walking along the string."""
        return self._cell_of_dart.get((piece, True), -1), self._cell_of_dart.get((piece, False), -1)

    @cached_property
    def _cell_of_dart(self) -> dict[Dart, int]:
        return {dart: i for i, cell in enumerate(self.cells) for dart in cell.darts}

    def closure(self) -> Code:
        """The signed Gauss code of the string closed over the top.

        Both ends rise above everything and join far away: seen from above,
        the closing arc runs from the tip's cell to S1's cell along a shortest
        path of cells, over every piece it meets. For a string cut from a
        closed knot the two cells are one and the closure adds no crossing.
        """
        path = self._closing_path()
        n = self.passages
        # the closing arc's crossings are labelled ("arc", i) beside the code's own
        hand: dict[int | tuple[str, int], int] = dict(enumerate(self.handedness, start=1))
        entries: list[tuple[int | tuple[str, int], bool]] = []
        for p in range(n + 1):
            for i, (piece, left_to_right) in enumerate(path):
                if piece == p:
                    entries.append((("arc", i), False))
                    hand[("arc", i)] = 1 if left_to_right else -1
            if p < n:
                entries.append((self.code.labels[p], self.code.over[p]))
        # the arc runs from the tip to S1: its crossings come last, over
        entries += [(("arc", i), True) for i in range(len(path))]
        return Code.from_entries(entries, handedness=hand, name=self.code.name, notation="closure")

    def _closing_path(self) -> list[tuple[int, bool]]:
        """Pieces the closing arc crosses, tip cell to S1 cell: (piece, from its left)."""
        n = self.passages
        tip = self.exterior
        s1 = next(i for i, c in enumerate(self.cells) if (0, False) in c.darts)
        import networkx as nx  # here: weave and the table's knots never need it

        graph: nx.Graph[int] = nx.Graph()
        graph.add_nodes_from(range(len(self.cells)))
        for piece in range(n + 1):
            left, right = self.cells_of(piece)
            if left != right and not graph.has_edge(left, right):
                graph.add_edge(left, right, piece=piece)
        cells = nx.shortest_path(graph, tip, s1)
        path = []
        for a, b in pairwise(cells):
            piece = graph.edges[a, b]["piece"]
            path.append((piece, self.cells_of(piece)[0] == a))
        return path

    def pd_code(self) -> list[tuple[int, int, int, int]]:
        """The PD code (KnotTheory convention) of the string closed over the top."""
        return pd_of(self.closure())

    def mirror(self) -> Diagram:
        """The mirror image: every crossing changes hand, cells walk the other way."""
        code = self.code
        if code.handedness is not None:
            code = dataclasses.replace(code, handedness=tuple(-h for h in code.handedness))
        return _build(code, self.closed, _reflect(self.rotation))


def extreme_segments(diagram: Diagram, sequence: tuple[int, ...]) -> tuple[tuple[int, int], ...]:
    """Pairs of consecutive exterior crossings along a weaving sequence (paper §3.2).

    The crossings of the sequence are taken in the order given; an *extreme
    segment* runs between two of them that are exterior crossings.
    """
    ext = set(diagram.exterior_crossings)
    marks = [c for c in sequence if c in ext]
    return tuple(pairwise(marks))


def realise(code: Code, closed: bool = True) -> Diagram:
    """Find a planar realisation of ``code``, or raise :class:`KnotInputError`.

    With crossing signs (``code.handedness``) the rotation at every crossing
    is fixed and only checked for planarity. Without them a planarity test
    (networkx's, linear time) on a graph where each crossing is a wheel, whose
    rim fixes that each strand goes straight through, finds one; the
    chirality it realises is in ``handedness``.

    >>> from knotloom.knots.notation import read_knot
    >>> realise(read_knot("1+ 2- 1- 2+"))
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: the code 1+ 2- 1- 2+ has no planar realisation (a virtual knot)
    >>> realise(read_knot("1+ 2- 1- 2+"), closed=False).code.crossings
    2
    """
    if code.handedness is not None:
        rotation = tuple(
            crossing_ends(u, o, s)
            for (u, o), s in zip(code.crossing_passages(), code.handedness, strict=True)
        )
    else:
        if closed and not planar(code):  # refused in linear time, before the graph
            raise _virtual(code)
        rotation = _planar_rotation(code, closed)
    return _build(code, closed, rotation)


def check_planar(code: Code, closed: bool = True) -> None:
    """Raise the :class:`KnotInputError` :func:`realise` raises when ``code`` has
    no planar realisation, in linear time for a closed code without crossing
    signs (:func:`~knotloom.knots.planar.planar`), without finding the rotation.

    >>> from knotloom.knots.notation import read_knot
    >>> check_planar(read_knot("1+ 2- 1- 2+"))
    Traceback (most recent call last):
    ...
    knotloom.errors.KnotInputError: the code 1+ 2- 1- 2+ has no planar realisation (a virtual knot)
    """
    if code.handedness is not None or not closed:
        realise(code, closed)
    elif not planar(code):
        raise _virtual(code)


def _virtual(code: Code) -> KnotInputError:
    return KnotInputError(f"the code {code.describe()} has no planar realisation (a virtual knot)")


def _sign_of(rotation: CrossingEnds, under: int, over: int) -> int:
    return 1 if rotation == crossing_ends(under, over, 1) else -1


def _reflect(rotation: tuple[CrossingEnds, ...]) -> tuple:
    return tuple((r[0], r[3], r[2], r[1]) for r in rotation)


def _planar_rotation(code: Code, closed: bool) -> tuple[CrossingEnds, ...]:
    import networkx as nx  # here: a code with its crossing signs never needs it

    n = len(code.labels)
    graph: nx.Graph[object] = nx.Graph()
    rims: dict[PieceEnd, tuple[str, PieceEnd]] = {}
    for j, (under, over) in enumerate(code.crossing_passages(), start=1):
        u_in, u_out = passage_ends(under)
        o_in, o_out = passage_ends(over)
        cycle = [u_in, o_in, u_out, o_out]
        for end in cycle:
            rims[end] = ("rim", end)
            graph.add_edge(("hub", j), ("rim", end))
        for a, b in zip(cycle, cycle[1:] + cycle[:1], strict=True):
            graph.add_edge(("rim", a), ("rim", b))
    for piece in range(1, n):
        graph.add_edge(rims[(piece, 0)], rims[(piece, 1)])
    graph.add_edge("S1", rims[(0, 1)])
    graph.add_edge(rims[(n, 0)], "S2")
    if closed:
        graph.add_edge("S2", "S1")
    drawable, embedding = nx.check_planarity(graph)
    if not drawable or not isinstance(embedding, nx.PlanarEmbedding):
        raise _virtual(code)
    rotation = []
    for j, (under, _) in enumerate(code.crossing_passages(), start=1):
        cw = [node[1] for node in embedding.neighbors_cw_order(("hub", j))]
        ccw = cw[::-1]
        start = ccw.index(passage_ends(under)[0])
        rotation.append(tuple(ccw[start:] + ccw[:start]))
    return tuple(rotation)


def _build(code: Code, closed: bool, rotation: tuple) -> Diagram:
    n = len(code.labels)
    after: dict[PieceEnd, PieceEnd] = {}  # the end met next turning clockwise (face on the left)
    for ends in rotation:
        for i, end in enumerate(ends):
            after[end] = ends[i - 1]
    face_of: dict[Dart, int] = {}
    faces: list[tuple[list[Dart], list[int]]] = []
    # each face is walked from its least dart not yet walked, in dart order
    for start in product(range(n + 1), (False, True)):
        if start in face_of:
            continue
        dart, walk, corners = start, [], []
        while True:
            face_of[dart] = len(faces)
            walk.append(dart)
            piece, forward = dart
            arrive = (piece, 1) if forward else (piece, 0)
            if arrive in ((0, 0), (n, 1)):  # a free end: turn round
                dart = (piece, not forward)
            else:
                nxt = after[arrive]
                corners.append(code.labels[piece if forward else piece - 1])
                dart = (nxt[0], nxt[1] == 0)
            if dart == start:
                break
            if dart in face_of:
                raise KnotInputError(f"the code {code.describe()} has no planar realisation")
        faces.append((walk, corners))
    # Euler: V - E + F = 2 with V = k + 2 (crossings and both ends), E = n + 1 pieces
    if (code.crossings + 2) - (n + 1) + len(faces) != 2:
        what = " with these crossing signs" if code.handedness is not None else " (a virtual knot)"
        raise KnotInputError(f"the code {code.describe()} has no planar realisation{what}")
    tip_face = face_of[(n, True)]
    s1_face = face_of[(0, False)]
    if closed and tip_face != s1_face:
        raise KnotInputError(
            f"the code {code.describe()} has no planar realisation as a closed knot; "
            "use --open for an open string"
        )
    letters = iter(_labels(len(faces) - 1))
    cells = []
    for i, (walk, corners) in enumerate(faces):
        label = "ext" if i == tip_face else next(letters)
        cells.append(Cell(label, tuple(walk), tuple(corners)))
    handedness = tuple(
        _sign_of(r, u, o) for r, (u, o) in zip(rotation, code.crossing_passages(), strict=True)
    )
    if code.handedness is not None and handedness != code.handedness:
        raise AssertionError("rotation does not match the given crossing signs")
    return Diagram(code, closed, tuple(rotation), handedness, tuple(cells), tip_face)


def _labels(count: int) -> list[str]:
    """A, B, ..., Z, AA, AB, ...: the paper's cell letters."""
    out = []
    for i in range(count):
        label, i = "", i + 1
        while i:
            i, r = divmod(i - 1, 26)
            label = string.ascii_uppercase[r] + label
        out.append(label)
    return out
