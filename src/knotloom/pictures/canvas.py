"""An SVG canvas in millimetres, y up as on the table, and its rasterisation.

Pictures are built as SVG trees directly, a few milliseconds each, and turned
into PNG only when one is asked for, by resvg with the DejaVu fonts matplotlib
ships (so a machine without system fonts still draws the labels).

>>> c = Canvas((0.0, 0.0), (10.0, 10.0))
>>> c.circle((5, 5), 1, fill="#000")
>>> c.text((5, 8), "S1 & tip", size=2)
>>> print(c.svg().split("/>")[-1])
<text x="5.00" y="2.00" font-size="2.0" fill="#1b2a41" text-anchor="start">S1 &amp; tip</text></svg>
"""

from __future__ import annotations

import itertools
import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

__all__ = ["BACKGROUND", "Canvas", "Point", "broken_runs", "to_png"]

BACKGROUND = "#fbfaf7"
Point = Sequence[float] | np.ndarray


class Canvas:
    """Shapes in table millimetres from ``lo`` to ``hi``, drawn in order. The
    document is an XML tree: every text and attribute is escaped by
    ElementTree, none pasted into markup."""

    def __init__(self, lo: Point, hi: Point, title: str = "") -> None:
        self.lo = (float(lo[0]), float(lo[1]))
        self.hi = (float(hi[0]), float(hi[1]))
        width, height = self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]
        self._root = ET.Element(
            "svg",
            {
                "xmlns": "http://www.w3.org/2000/svg",
                "width": f"{width:.1f}mm",
                "height": f"{height:.1f}mm",
                "viewBox": f"0 0 {width:.2f} {height:.2f}",
                "font-family": "DejaVu Sans, sans-serif",
            },
        )
        ET.SubElement(self._root, "title").text = title or "knotloom"
        self._add("rect", width=f"{width:.2f}", height=f"{height:.2f}", fill=BACKGROUND)
        self._heads: set[str] = set()

    def _add(self, tag: str, parent: ET.Element | None = None, /, **attrs: str) -> ET.Element:
        return ET.SubElement(self._root if parent is None else parent, tag, attrs)

    def xy(self, p: Point) -> tuple[float, float]:
        """A table point in the SVG's frame, whose y runs down."""
        return float(p[0]) - self.lo[0], self.hi[1] - float(p[1])

    def _points(self, points: Iterable[Point]) -> str:
        return " ".join("{:.2f},{:.2f}".format(*self.xy(p)) for p in points)

    def polyline(
        self,
        points: Iterable[Point],
        color: str,
        width: float,
        opacity: float = 1.0,
        dash: float | None = None,
    ) -> None:
        line = self._add(
            "polyline",
            points=self._points(points),
            stroke=color,
            **{"stroke-width": f"{width:.2f}", "stroke-linejoin": "round"},
            **{"stroke-linecap": "round", "fill": "none"},
        )
        if dash:
            line.set("stroke-dasharray", f"{dash:.2f}")
        if opacity < 1:
            line.set("stroke-opacity", f"{opacity:g}")

    def polygon(self, points: Iterable[Point], fill: str, opacity: float = 1.0) -> None:
        self._add(
            "polygon", points=self._points(points), fill=fill, **{"fill-opacity": f"{opacity:g}"}
        )

    def circle(
        self, centre: Point, radius: float, fill: str = "none", stroke: str = "", width: float = 0
    ) -> None:
        x, y = self.xy(centre)
        dot = self._add("circle", cx=f"{x:.2f}", cy=f"{y:.2f}", r=f"{radius:.2f}", fill=fill)
        if stroke:
            dot.set("stroke", stroke)
            dot.set("stroke-width", f"{width:.2f}")

    def square(self, centre: Point, half: float, fill: str) -> None:
        x, y = self.xy(centre)
        side = f"{2 * half:.2f}"
        self._add(
            "rect", x=f"{x - half:.2f}", y=f"{y - half:.2f}", width=side, height=side, fill=fill
        )

    def arrow(
        self, start: Point, end: Point, color: str, width: float, under: Sequence[Point] = ()
    ) -> None:
        """An arrow from ``start`` to ``end``, broken on either side of each
        point of ``under`` (where what it shows passes under a strand)."""
        self.arrow_along([start, end], color, width, under)

    def arrow_along(
        self, points: Sequence[Point], color: str, width: float, under: Sequence[Point] = ()
    ) -> None:
        """An arrow along the path ``points``, its head at the last, broken on
        either side of each point of ``under`` (in order along the path: a
        path that crosses itself passes under at one visit, not both)."""
        path = [np.asarray(p, dtype=float)[:2] for p in points]
        head = "head" + color.lstrip("#")
        if head not in self._heads:  # one arrowhead per colour: resvg has no context-stroke
            self._heads.add(head)
            marker = self._add(
                "marker",
                self._add("defs"),
                id=head,
                viewBox="0 0 10 10",
                refX="7",
                refY="5",
                markerWidth="3.5",
                markerHeight="3.5",
                orient="auto",
            )
            self._add("path", marker, d="M0,0 L10,5 L0,10 z", fill=color)
        legs = list(itertools.pairwise(path))
        shares: list[list[float]] = [[] for _ in legs]
        leg = 0
        for q in (np.asarray(q, dtype=float)[:2] for q in under):
            for k in range(leg, len(legs)):  # the first piece on from the last break
                a, b = legs[k]
                t = float(np.dot(q - a, b - a)) / max(float(np.dot(b - a, b - a)), 1e-18)
                if 0.0 <= t <= 1.0 and float(np.linalg.norm(q - a - t * (b - a))) <= width:
                    shares[k].append(t)
                    leg = k
                    break
        for k, (a, b) in enumerate(legs):
            half = width * 2.5 / max(float(np.linalg.norm(b - a)), 1e-9)
            pieces, low = [], 0.0
            for t in sorted(shares[k]):
                if t - half > low:
                    pieces.append((low, t - half))
                low = max(low, t + half)
            pieces.append((low, 1.0))
            for n, (t0, t1) in enumerate(pieces):
                (x0, y0), (x1, y1) = self.xy(a + t0 * (b - a)), self.xy(a + t1 * (b - a))
                line = self._add(
                    "line",
                    x1=f"{x0:.2f}",
                    y1=f"{y0:.2f}",
                    x2=f"{x1:.2f}",
                    y2=f"{y1:.2f}",
                    stroke=color,
                    **{"stroke-width": f"{width:.2f}", "stroke-linecap": "round"},
                )
                if k == len(legs) - 1 and n == len(pieces) - 1:
                    line.set("marker-end", f"url(#{head})")

    def text(
        self,
        at: Point,
        words: str,
        size: float,
        color: str = "#1b2a41",
        anchor: str = "start",
        style: Mapping[str, str] | None = None,
    ) -> None:
        """``words`` at ``at``; ``style``: more SVG attributes (bold, italic, centred)."""
        x, y = self.xy(at)
        attrs = {"font-size": f"{size:.1f}", "fill": color, "text-anchor": anchor, **(style or {})}
        self._add("text", x=f"{x:.2f}", y=f"{y:.2f}", **attrs).text = words

    def string(
        self, points: np.ndarray, under: set[int], color: str, width: float, dashed_from: int = -1
    ) -> None:
        """A string through ``points`` (table x, y) with a gap in it on either
        side of each point in ``under``, where it passes under another strand,
        so over and under read as on a knot diagram; from ``dashed_from`` on,
        thin and dashed (not laid yet)."""
        end = len(points) if dashed_from < 0 else dashed_from + 1
        for run in broken_runs(points[:end], under, width * 1.6):
            self.polyline(run, color, width)
        if dashed_from >= 0:
            self.polyline(points[dashed_from:], color, width / 2, dash=width)

    def curve(self, points: np.ndarray, color: str, width: float) -> None:
        """A 3D string seen from above: wherever two of its pieces cross, the
        lower one breaks, so over and under read as the string lies."""
        pts = np.asarray(points, dtype=float)
        run = _arc_lengths(pts[:, :2])
        for piece in _gapped(pts[:, :2], run, _under_positions(pts, run), width * 1.6):
            self.polyline(piece, color, width)

    def svg(self) -> str:
        """The finished document."""
        return ET.tostring(self._root, encoding="unicode")


def to_png(svg: str, dpi: float = 110) -> bytes:
    """The SVG rasterised to PNG bytes at ``dpi`` (its sizes are in millimetres)."""
    import importlib.util

    import resvg_py

    spec = importlib.util.find_spec("matplotlib")  # its fonts, without importing it
    roots = spec.submodule_search_locations if spec else None
    fonts = [os.path.join(roots[0], "mpl-data", "fonts", "ttf")] if roots else []
    return bytes(
        resvg_py.svg_to_bytes(
            svg_string=svg,
            dpi=dpi,
            font_dirs=fonts,
            skip_system_fonts=bool(fonts),
            sans_serif_family="DejaVu Sans",
        )
    )


def broken_runs(points: np.ndarray, under: set[int], gap: float) -> list[list[np.ndarray]]:
    """The pieces of a polyline drawn with a gap of ``gap`` on either side of
    each point in ``under``: how a knot diagram shows an under-strand.

    >>> [len(r) for r in broken_runs(np.array([[0, 0], [10, 0], [20, 0]]), {1}, 2.0)]
    [2, 2]
    """
    xy = np.asarray(points, dtype=float)
    run = _arc_lengths(xy)
    return _gapped(xy, run, [float(run[i]) for i in under if i < len(xy)], gap)


def _arc_lengths(xy: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])


def _gapped(
    xy: np.ndarray, run: np.ndarray, unders: list[float], gap: float
) -> list[list[np.ndarray]]:
    """The polyline ``xy`` (arc lengths ``run``) less ``gap`` on either side of
    each arc length in ``unders``."""
    # a crossing at a vertex of a loose string is found from both its pieces: once is enough
    cuts = sorted({round(at, 6) for at in unders})
    pieces: list[list[np.ndarray]] = []
    start = 0.0
    for at in cuts:
        if at - gap > start:
            pieces.append(_stretch(xy, run, start, at - gap))
        start = max(start, at + gap)
    if float(run[-1]) > start:
        pieces.append(_stretch(xy, run, start, float(run[-1])))
    return pieces


def _under_positions(pts: np.ndarray, run: np.ndarray) -> list[float]:
    """Arc lengths (seen from above) where the string passes under itself."""
    xy = pts[:, :2]
    a, d = xy[:-1], np.diff(xy, axis=0)
    out = []
    eps = 1e-9
    for i in range(len(d) - 2):
        b, e = a[i + 2 :], d[i + 2 :]
        den = d[i, 0] * e[:, 1] - d[i, 1] * e[:, 0]
        w = b - a[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
            u = (w[:, 0] * d[i, 1] - w[:, 1] * d[i, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t >= -eps) & (t <= 1 + eps) & (u >= -eps) & (u <= 1 + eps)
        for k in np.flatnonzero(hit):
            j = i + 2 + int(k)
            ti, tj = float(np.clip(t[k], 0, 1)), float(np.clip(u[k], 0, 1))
            zi = pts[i, 2] + ti * (pts[i + 1, 2] - pts[i, 2])
            zj = pts[j, 2] + tj * (pts[j + 1, 2] - pts[j, 2])
            si = run[i] + ti * (run[i + 1] - run[i])
            sj = run[j] + tj * (run[j + 1] - run[j])
            if abs(si - sj) > eps:  # not the curve meeting itself at a shared point
                out.append(float(si if zi < zj else sj))
    return out


def _stretch(xy: np.ndarray, run: np.ndarray, a: float, b: float) -> list[np.ndarray]:
    """The polyline between arc lengths ``a`` and ``b``."""
    # run never decreases, so the points strictly between a and b are one slice
    inner = list(xy[np.searchsorted(run, a, "right") : np.searchsorted(run, b, "left")])
    ends = [np.array([np.interp(s, run, xy[:, 0]), np.interp(s, run, xy[:, 1])]) for s in (a, b)]
    return [ends[0], *inner, ends[1]]
