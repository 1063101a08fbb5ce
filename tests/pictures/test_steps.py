from __future__ import annotations

import itertools
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from knotloom.knots import read_knot
from knotloom.pictures.canvas import Canvas, to_png
from knotloom.pictures.steps import step_panels, untangle_panels
from knotloom.pictures.svg import STRING, WEFT
from knotloom.planning import plan, untangle

SVG = "{http://www.w3.org/2000/svg}"


def _string_pieces(svg: str) -> list[ET.Element]:
    root = ET.fromstring(svg)
    return [e for e in root.iter(SVG + "polyline") if e.get("stroke") == STRING]


def test_the_layout_panel_breaks_the_string_once_per_under_passage() -> None:
    p = plan(read_knot("double-coin"))
    first, warp, *_ = step_panels(p.fixtures, p.motion)
    assert len(_string_pieces(first.svg)) == 1 + p.layout.weave.code.crossings
    dashed = [e for e in _string_pieces(warp.svg) if e.get("stroke-dasharray")]
    assert len(dashed) == 1, "the string not laid yet is drawn once, dashed"


def test_a_loose_string_breaks_where_it_passes_under_itself() -> None:
    c = Canvas((-1, -1), (11, 11))
    # the first piece runs low, the third high across it at (5, 5)
    c.curve(np.array([(0, 0, 0), (10, 10, 0), (10, 0, 5), (0, 10, 5)], float), STRING, 1.0)
    pieces = _string_pieces(c.svg())
    assert len(pieces) == 2
    sx, sy = (float(v) for v in pieces[0].get("points", "").split()[-1].split(","))
    x, y = sx + c.lo[0], c.hi[1] - sy  # back from the SVG's frame to the table's
    gap = 1.6 / np.sqrt(2)  # 1.6 widths along the diagonal piece
    assert abs(x - (5 - gap)) < 0.01 and abs(y - (5 - gap)) < 0.01


def test_untangle_panels_draw_each_crossing_of_the_loose_knot() -> None:
    p = plan(read_knot("3_1"))
    undo = untangle(p.fixtures.array)
    rod, pull = untangle_panels(undo)
    assert rod.name == "01-untangle-1-rod" and pull.name == "02-untangle-1-pull"
    assert len(_string_pieces(rod.svg)) == 1 + 3


def test_panels_rasterise_to_png_with_their_labels() -> None:
    p = plan(read_knot("3_1"))
    png = to_png(step_panels(p.fixtures, p.motion)[0].svg, dpi=30)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def _segments_through(svg: str, q: np.ndarray) -> list[np.ndarray]:
    """The directions of the string's drawn pieces that pass through ``q``."""
    out = []
    for piece in _string_pieces(svg):
        pts = np.array(
            [[float(v) for v in xy.split(",")] for xy in piece.get("points", "").split()]
        )
        for a, b in itertools.pairwise(pts):
            d = b - a
            t = np.clip(np.dot(q - a, d) / max(np.dot(d, d), 1e-12), 0, 1)
            if np.linalg.norm(a + t * d - q) < 0.02:
                out.append(d / np.linalg.norm(d))
    return out


@pytest.mark.parametrize("name", ["double-coin", "7_1", "8_19"])
def test_every_panel_draws_each_crossing_over_and_under_as_planned(name: str) -> None:
    p = plan(read_knot(name))
    fix, code = p.fixtures, p.layout.weave.code
    pts = fix.array[:, :2]
    index = fix.passage_points()
    for panel in step_panels(fix, p.motion):
        root = ET.fromstring(panel.svg)
        s1 = next(c for c in root.iter(SVG + "circle") if c.get("fill") == STRING)
        shift = np.array([float(s1.get("cx", 0)) - pts[0, 0], float(s1.get("cy", 0)) + pts[0, 1]])
        svg_pts = np.column_stack([shift[0] + pts[:, 0], shift[1] - pts[:, 1]])
        laid_upto = len(pts)
        for e in _string_pieces(panel.svg):
            if e.get("stroke-dasharray"):  # the part not laid yet: no crossing made there
                first = np.array([float(v) for v in e.get("points", "").split()[0].split(",")])
                laid_upto = int(np.argmin(np.linalg.norm(svg_pts - first, axis=1)))
        not_yet = {lab for pos, (lab, _) in enumerate(code.entries()) if index[pos] > laid_upto}
        for pos, (label, over) in enumerate(code.entries()):
            if label in not_yet:
                continue
            i = index[pos]
            q = svg_pts[i]
            along = pts[i + 1] - pts[i - 1]
            along = np.array([along[0], -along[1]]) / np.linalg.norm(along)
            through = [abs(float(np.dot(d, along))) for d in _segments_through(panel.svg, q)]
            drawn = any(c > 0.99 for c in through)
            assert drawn == over, f"{name} {panel.name}: crossing {code.user(label)}"


@pytest.mark.parametrize("name", ["double-coin", "8_19"])  # a straight pass, a polyline one
def test_the_weft_arrow_follows_the_pass_and_breaks_where_it_goes_under(name: str) -> None:
    p = plan(read_knot(name))
    fix, code = p.fixtures, p.layout.weave.code
    pts, index = fix.array[:, :2], fix.passage_points()
    ph = next(x for x in p.motion.phases if x.kind == "weave")
    panel = next(x for x in step_panels(fix, p.motion) if x.name.startswith("03-weft"))
    root = ET.fromstring(panel.svg)
    title = root.findtext(SVG + "title") or ""
    assert title.endswith("polyline weft pass" if name == "8_19" else "straight weft pass")
    s1 = next(c for c in root.iter(SVG + "circle") if c.get("fill") == STRING)
    shift = np.array([float(s1.get("cx", 0)) - pts[0, 0], float(s1.get("cy", 0)) + pts[0, 1]])
    arrow = [
        np.array([[float(e.get(f"{c}{k}", 0)) for c in "xy"] for k in "12"])
        for e in root.iter(SVG + "line")
        if e.get("stroke") == WEFT
    ]
    grasp = int(np.argmin(np.linalg.norm(fix.array - np.asarray(ph.waypoints[0]), axis=1)))
    checked = 0
    for pos, (label, over) in enumerate(code.entries()):
        i = index[pos]
        if not grasp < i <= ph.span[1]:
            continue  # the pass draws the string from its grasp on
        q = np.array([shift[0] + pts[i, 0], shift[1] - pts[i, 1]])
        along = pts[i + 1] - pts[i - 1]
        along = np.array([along[0], -along[1]]) / np.linalg.norm(along)
        through = False
        for a, b in arrow:
            d = b - a
            t = np.clip(np.dot(q - a, d) / max(np.dot(d, d), 1e-12), 0, 1)
            if np.linalg.norm(a + t * d - q) < 0.02:
                through |= abs(float(np.dot(d / np.linalg.norm(d), along))) > 0.99
        assert through == over, f"{name}: the pass at crossing {code.user(label)}"
        checked += 1
    assert checked >= 4


def _pdf_string_runs(page: Any, pt_per_mm: float) -> list[np.ndarray]:
    """The string's drawn pieces on a PDF page, in millimetres from the page's
    lower left corner, read from the page's vector paths by their colour."""
    rgb = tuple(int(STRING[i : i + 2], 16) / 255 for i in (1, 3, 5))
    runs = []
    for item in [*page.curves, *page.lines]:
        colour = item.get("stroking_color")
        if not isinstance(colour, tuple) or len(colour) != 3:
            continue
        if max(abs(a - b) for a, b in zip(colour, rgb, strict=True)) > 0.01:
            continue
        runs.append(np.array([(x, page.height - top) for x, top in item["pts"]]) / pt_per_mm)
    return runs


def _distance_to_polyline(q: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Each point of ``q``'s distance to the polyline ``line``."""
    a, b = line[:-1], line[1:]
    d = b - a
    t = np.clip(
        np.einsum("qsk,sk->qs", q[:, None, :] - a[None], d) / np.maximum((d * d).sum(1), 1e-12),
        0,
        1,
    )
    return np.linalg.norm(a[None] + t[..., None] * d[None] - q[:, None, :], axis=2).min(axis=1)


@pytest.mark.parametrize("name", ["double-coin", "7_1", "8_19"])
def test_the_pinboard_pdf_draws_each_crossing_over_and_under_as_planned(
    name: str, tmp_path: Path
) -> None:
    """Read back from the PDF itself: where the string is drawn on each page,
    and its searchable text. The page's offset on the board is found by fitting
    the drawn string onto the plan's, so the check trusts nothing but the file."""
    import pdfplumber

    from knotloom.pictures.pinboard import MARGIN_MM, write_pinboard

    p = plan(read_knot(name))
    fix, code = p.fixtures, p.layout.weave.code
    pts = fix.array[:, :2]
    index = fix.passage_points()
    pdf_path = tmp_path / "pinboard.pdf"
    write_pinboard(pdf_path, fix, p.motion, name)
    words: set[str] = set()
    checked: set[int] = set()
    with pdfplumber.open(pdf_path) as pdf:
        for page in pdf.pages:
            words |= {w["text"] for w in page.extract_words()}
            runs = _pdf_string_runs(page, 72 / 25.4)
            assert runs, f"{name}: page {page.page_number} has no string on it"
            # an interior corner of a drawn piece is a corner of the plan's string (a
            # page with none, such as one the tip's lead-out alone reaches, cannot be placed)
            corner = next((r[1] for r in runs if len(r) > 2), None)
            if corner is None:
                continue
            drawn = np.vstack(runs)
            fits = [
                corner - q
                for q in pts
                if _distance_to_polyline(drawn - (corner - q), pts).max() < 0.05
            ]
            assert fits, f"{name}: the PDF's string is not the plan's"
            shift = fits[0]
            assert all(np.linalg.norm(f - shift) < 0.05 for f in fits)
            inner_lo = np.full(2, MARGIN_MM + 3)
            inner_hi = np.array([page.width, page.height]) * 25.4 / 72 - MARGIN_MM - 3
            for pos, (_, over) in enumerate(code.entries()):
                q = pts[index[pos]] + shift
                if not (np.all(q > inner_lo) and np.all(q < inner_hi)):
                    continue  # clipped at this page's edge: another page shows it
                along = pts[index[pos] + 1] - pts[index[pos] - 1]
                along /= np.linalg.norm(along)
                through = False
                for run in runs:
                    for a, b in itertools.pairwise(run):
                        d = b - a
                        t = np.clip(np.dot(q - a, d) / max(np.dot(d, d), 1e-12), 0, 1)
                        if np.linalg.norm(a + t * d - q) < 0.05:
                            through |= abs(float(np.dot(d / np.linalg.norm(d), along))) > 0.99
                assert through == over, f"{name}: crossing {code.user(code.labels[pos])}"
                checked.add(pos)
    assert checked == set(range(len(code.entries()))), "every passage is on some page"
    assert {code.user(c) for c in code.labels} | {"S1", "tip"} <= words
