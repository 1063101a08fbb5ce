from __future__ import annotations

import xml.etree.ElementTree as ET

import shapely

from knotloom import lay_out, read_knot, weave
from knotloom.pictures.svg import cell_polygons, layout_svg

SVG = "{http://www.w3.org/2000/svg}"


def test_layout_svg_shows_crossings_cells_and_the_weft() -> None:
    lay = lay_out(weave(read_knot("double-coin")))
    root = ET.fromstring(layout_svg(lay, "double coin"))
    texts = [t.text for t in root.iter(SVG + "text")]
    for label in "12345678":
        assert label in texts
    assert "exterior cell" in texts and "tip" in texts and "S1" in texts
    interior = len(lay.diagram.cells) - 1
    assert sum(1 for t in texts if t and t.isalpha() and t.isupper()) == interior
    lines = list(root.iter(SVG + "polyline"))
    # one highlighted weft line, and the string broken once per under-passage
    assert len(lines) == 1 + 1 + lay.weave.code.crossings


def test_a_polyline_weft_line_is_highlighted_along_its_bends() -> None:
    # 8_19: its one line bends round corner rods; a chord from end to end would
    # cut across the board
    lay = lay_out(weave(read_knot("8_19"), "left", 14))
    (line,) = lay.weft_lines
    assert line.kind == "polyline"
    root = ET.fromstring(layout_svg(lay))
    drawn = next(iter(root.iter(SVG + "polyline"))).get("points", "").split()
    assert len(drawn) == line.last - line.first + 1 > 2


def test_cell_polygons_tile_the_bounded_region() -> None:
    lay = lay_out(weave(read_knot("7_1")))
    polygons = [shapely.Polygon(ring) for ring in cell_polygons(lay).values()]
    assert all(p.is_valid and p.area > 0 for p in polygons)
    union = shapely.union_all(polygons)
    assert abs(union.area - sum(p.area for p in polygons)) < 1e-6


HOSTILE = '3_1</title><script>alert("x")</script><title>$\\frac{$ & <!-- "q" \'a\''


def test_a_hostile_knot_name_is_text_in_the_svg() -> None:
    lay = lay_out(weave(read_knot("3_1")))
    root = ET.fromstring(layout_svg(lay, HOSTILE))  # well-formed: it parses
    titles = list(root.iter(SVG + "title"))
    assert [t.text for t in titles] == [HOSTILE]
    assert not list(root.iter(SVG + "script"))
