"""Orthogonal drawing of a diagram by topology-shape-metrics (Tamassia).

*Shape*: every crossing has four 90° angles, so both strands pass straight
through it, and the only freedom is where the string bends. Walking each cell
with the cell on the left, its turns add up to +4 quarter turns (-4 for the
exterior cell); a crossing corner turns +1, a free end -2. A bend on a piece
turns +1 for the cell on one side and -1 for the other: a unit of flow from
one cell to its neighbour. A minimum-cost flow (networkx's network simplex)
then gives the fewest bends; a piece that must stay straight gets capacity 0,
and infeasibility says exactly when no drawing has them all straight.

*Metrics*: bends become vertices; a bounding box is joined to the drawing by
one edge; every cell is cut into rectangles by extending each reflex corner
to the first boundary edge that turns back (rotation +1); then x and y are
longest paths in the two orders of the rectangles' sides. Coordinates are
integers: a grid drawing with 90° crossings and unit minimum feature size.

>>> from knotloom.knots.notation import read_knot
>>> from knotloom.knots.diagram import realise
>>> drawing = draw(realise(read_knot("1+ 2- 3+ 1- 2+ 3-")))
>>> drawing.bends, len(drawing.points)
(5, 13)
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable
from dataclasses import dataclass

import networkx as nx

from knotloom.errors import StraightnessInfeasible
from knotloom.knots.diagram import Diagram

__all__ = ["COSTLY_BEND", "STEP", "OrthogonalDrawing", "draw", "shape"]

#: What a bend on a polyline pass costs against one elsewhere: each corner of a
#: pass is a rod the trailing string is drawn round, and the friction of every
#: wrap multiplies the tension the hand needs (capstan), so a pass had better
#: turn little; elsewhere a bend is a rod the warp is laid round once.
COSTLY_BEND = 6

E, N, W, S = 0, 1, 2, 3
STEP = {E: (1, 0), N: (0, 1), W: (-1, 0), S: (0, -1)}


@dataclass(frozen=True)
class OrthogonalDrawing:
    """A grid drawing of the string from S1 to the tip.

    ``points`` are the integer grid points of the polyline: both ends, every
    bend, and every passage through a crossing. ``passage_index[p]`` is where
    passage p lies in ``points``.
    """

    points: tuple[tuple[int, int], ...]
    passage_index: tuple[int, ...]
    turns: tuple[tuple[int, ...], ...]  # per piece, +1 left, -1 right, walking along it

    @property
    def bends(self) -> int:
        return sum(len(t) for t in self.turns)


def shape(
    diagram: Diagram, straight: Iterable[int] = (), costly: Iterable[int] = ()
) -> tuple[tuple[int, ...], ...]:
    """The bends of each piece in a minimum-bend orthogonal shape; a bend on
    a piece in ``costly`` counts :data:`COSTLY_BEND` bends.

    Raises :class:`StraightnessInfeasible` when the pieces in ``straight``
    cannot all stay straight.
    """
    keep = set(straight)
    dear = set(costly)
    n = diagram.passages
    flow_net: nx.DiGraph[object] = nx.DiGraph()
    for i, cell in enumerate(diagram.cells):
        corners = len(cell.crossings) - 2 * sum(
            1 for piece, fwd in cell.darts if (piece, fwd) in ((0, False), (n, True))
        )
        target = -4 if i == diagram.exterior else 4
        flow_net.add_node(i, demand=target - corners)
    sides = [diagram.cells_of(piece) for piece in range(n + 1)]
    for piece, (left, right) in enumerate(sides):
        if left == right:
            continue  # a bend here would turn the same cell both ways: never needed
        capacity = 0 if piece in keep else 4 * n + 8
        # one unit from right to left is a left turn walking along the piece
        for a, b in ((right, left), (left, right)):
            key = (a, b, piece)
            mid = ("arc", *key)
            weight = COSTLY_BEND if piece in dear else 1
            flow_net.add_edge(a, mid, weight=weight, capacity=capacity)
            flow_net.add_edge(mid, b, weight=0, capacity=capacity)
    try:
        flow = nx.min_cost_flow(flow_net)
    except nx.NetworkXUnfeasible as error:
        raise StraightnessInfeasible("the straight pieces cannot all be kept straight") from error
    turns = []
    for piece, (left, right) in enumerate(sides):
        if left == right:
            turns.append(())
            continue
        lefts = flow[right].get(("arc", right, left, piece), 0)
        rights = flow[left].get(("arc", left, right, piece), 0)
        turns.append((1,) * lefts + (-1,) * rights)
    return tuple(turns)


def draw(
    diagram: Diagram, straight: Iterable[int] = (), costly: Iterable[int] = ()
) -> OrthogonalDrawing:
    """A minimum-bend orthogonal grid drawing keeping ``straight`` pieces
    straight, bending ``costly`` ones only where that saves bends elsewhere."""
    turns = shape(diagram, straight, costly)
    graph, chain = _orthogonal_graph(diagram, turns)
    _refine(graph)
    xy = _compact(graph)
    points: list[tuple[int, int]] = []
    passage_index = []
    for piece, nodes in enumerate(chain):
        for node in nodes[(1 if piece else 0) :]:
            points.append(xy[node])
        if piece < diagram.passages:
            passage_index.append(len(points) - 1)
    return OrthogonalDrawing(tuple(points), tuple(passage_index), turns)


# --- shape to an orthogonal graph -------------------------------------------------------

Node = tuple
Ports = dict[Node, dict[int, Node]]


def _orthogonal_graph(diagram: Diagram, turns: tuple[tuple[int, ...], ...]) -> tuple[Ports, list]:
    """Nodes with a neighbour in each used direction, and each piece's chain of nodes."""
    code, n = diagram.code, diagram.passages
    graph: Ports = {}
    chain = []
    port_of: dict[tuple[int, int], int] = {}  # the direction each end leaves its crossing
    heading = E
    for piece in range(n + 1):
        start = ("S1",) if piece == 0 else ("X", code.labels[piece - 1])
        stop = ("S2",) if piece == n else ("X", code.labels[piece])
        nodes = [start] + [("bend", piece, i) for i in range(len(turns[piece]))] + [stop]
        port_of[(piece, 0)] = heading
        for i, (a, b) in enumerate(itertools.pairwise(nodes)):
            _link(graph, a, b, heading)
            if i < len(turns[piece]):
                heading = (heading + turns[piece][i]) % 4
        port_of[(piece, 1)] = (heading + 2) % 4
        chain.append(nodes)
    for j, ends in enumerate(diagram.rotation, start=1):
        ports = [port_of[end] for end in ends]
        if any((ports[i] - ports[i - 1]) % 4 != 1 for i in range(4)):
            raise AssertionError(f"crossing {j} is drawn in the wrong cyclic order: {ports}")
    return graph, chain


def _link(graph: Ports, a: Node, b: Node, heading: int) -> None:
    for node, port, other in ((a, heading, b), (b, (heading + 2) % 4, a)):
        ports = graph.setdefault(node, {})
        if port in ports:
            raise AssertionError(f"port {port} of {node} used twice")
        ports[port] = other


# --- metrics: rectangular refinement, then compaction ----------------------------------


def _faces(graph: Ports) -> list[list[tuple[Node, int]]]:
    """Every face as a list of (node, heading leaving it), the face on the left."""
    seen: set[tuple[Node, int]] = set()
    faces = []
    for node in graph:
        for port in graph[node]:
            if (node, port) not in seen:
                face = _trace(graph, node, port)
                seen.update(face)
                faces.append(face)
    return faces


def _trace(graph: Ports, node: Node, out: int) -> list[tuple[Node, int]]:
    """The face on the left of the edge leaving ``node`` along ``out``."""
    face = []
    start = (node, out)
    current = start
    while True:
        face.append(current)
        v, d = current
        nxt = graph[v][d]
        back = (d + 2) % 4
        current = next((nxt, (back - k) % 4) for k in range(1, 5) if (back - k) % 4 in graph[nxt])
        if current == start:
            return face


def _turn(into: int, out: int) -> int:
    t = (out - into) % 4
    return {0: 0, 1: 1, 2: -2, 3: -1}[t]


def _rotation(face: list[tuple[Node, int]]) -> int:
    return sum(_turn(face[i - 1][1], face[i][1]) for i in range(len(face)))


def _refine(graph: Ports) -> None:
    """Add a bounding box and cut every inner face into rectangles, in place.

    A cut splits its face in two and puts a straight vertex on the edge it
    ends at, which only re-traces the face on that edge's other side.
    """
    _add_box(graph)
    todo = [f for f in _faces(graph) if _rotation(f) == 4]
    count = 0
    while todo:
        face = todo.pop()
        cut = _first_cut(face)
        if cut is None:
            continue  # a rectangle
        v, heading, a, b = cut
        port = next(p for p, other in graph[a].items() if other == b)
        mid = _split(graph, v, heading, a, b, count)
        count += 1
        back = (b, (port + 2) % 4)
        for i, other in enumerate(todo):
            if back in other:
                todo[i] = _trace(graph, *back)
        todo += [_trace(graph, v, heading), _trace(graph, mid, (heading + 2) % 4)]


def _add_box(graph: Ports) -> None:
    """Join a bounding box to the outer face by one edge from a free port."""
    outer = min(_faces(graph), key=_rotation)
    for node, _out in outer:
        for d in (N, W, S, E):
            if d not in graph[node] and _points_into_face(graph, node, d, outer):
                corners = [("box", i) for i in range(4)]
                anchor = ("box", "anchor")
                # the box side facing d holds the anchor; corners go counter-clockwise
                left, right = (d + 1) % 4, (d + 3) % 4
                _link(graph, node, anchor, d)
                _link(graph, anchor, corners[0], left)
                _link(graph, corners[0], corners[1], (d + 2) % 4)
                _link(graph, corners[1], corners[2], right)
                _link(graph, corners[2], corners[3], d)
                _link(graph, corners[3], anchor, left)
                return
    raise AssertionError("no free port on the outer face")


def _points_into_face(graph: Ports, node: Node, d: int, face: list[tuple[Node, int]]) -> bool:
    """True when the free direction d at node opens into this face."""
    for i, (v, out) in enumerate(face):
        if v != node:
            continue
        into = face[i - 1][1]
        back = (into + 2) % 4
        # directions strictly between out and back, turning clockwise from back
        k = 1
        while (back - k) % 4 != out:
            if (back - k) % 4 == d:
                return True
            k += 1
    return False


def _first_cut(face: list[tuple[Node, int]]) -> tuple[Node, int, Node, Node] | None:
    """A reflex corner, its incoming heading, and the edge that heading runs into.

    That edge, the *front* of the corner, is the first one after it along the
    face whose heading is a quarter turn left of the incoming heading.
    """
    m = len(face)
    for i in range(m):
        into = face[i - 1][1]
        rel = _turn(into, face[i][1])
        if rel >= 0:
            continue
        for j in range(1, m):
            node, out = face[(i + j) % m]
            rel += _turn(face[(i + j - 1) % m][1], out)
            if rel == 1:
                return face[i][0], into, node, face[(i + j + 1) % m][0]
    return None


def _split(graph: Ports, v: Node, heading: int, a: Node, b: Node, count: int) -> Node:
    """Put a new node on edge a-b and join v to it, leaving v along ``heading``."""
    port = next(p for p, other in graph[a].items() if other == b)
    mid = ("cut", count)
    del graph[a][port]
    del graph[b][(port + 2) % 4]
    _link(graph, a, mid, port)
    _link(graph, mid, b, port)
    _link(graph, v, mid, heading)
    return mid


def _compact(graph: Ports) -> dict[Node, tuple[int, int]]:
    """Integer coordinates: longest paths along each axis over the rectangles."""
    xy: dict[Node, list[int]] = {node: [0, 0] for node in graph}
    for axis, forward in ((0, E), (1, N)):
        same: nx.Graph[Node] = nx.Graph()
        same.add_nodes_from(graph)
        order: nx.DiGraph[int] = nx.DiGraph()  # over the classes of equal coordinate
        for node, ports in graph.items():
            for d, other in ports.items():
                if d % 2 != axis:  # moving along the other axis keeps this coordinate
                    same.add_edge(node, other)
        cls = {}
        for i, comp in enumerate(nx.connected_components(same)):
            for node in comp:
                cls[node] = i
        order.add_nodes_from(set(cls.values()))
        for node, ports in graph.items():
            if forward in ports:
                order.add_edge(cls[node], cls[ports[forward]])
        level = {c: 0 for c in order}
        for c in nx.topological_sort(order):
            for nxt in order.successors(c):
                level[nxt] = max(level[nxt], level[c] + 1)
        base = min(level.values())
        for node in graph:
            xy[node][axis] = level[cls[node]] - base
    return {node: (p[0], p[1]) for node, p in xy.items()}
