"""The self-contained interactive report: a 3D view (plotly) beside the steps."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import numpy as np

from knotloom.pictures.svg import HOLD_DOWN, ROD, STRING, SUPPORT, WEFT
from knotloom.pictures.words import SAYS
from knotloom.planning.fixtures import Fixtures
from knotloom.planning.motion import MotionPlan

__all__ = ["report_html"]


def report_html(fix: Fixtures, moves: MotionPlan, title: str, summary: Mapping[str, object]) -> str:
    """A self-contained interactive page (plotly, offline): the 3D string, the
    rods and supports, and the weft pass animated."""
    import plotly.graph_objects as go

    pts = fix.array
    traces = [
        go.Scatter3d(
            x=pts[:, 0],
            y=pts[:, 1],
            z=pts[:, 2],
            mode="lines",
            name="string",
            line={"color": STRING, "width": 8},
        )
    ]
    for kind, color in (("rod", ROD), ("support", SUPPORT), ("hold-down", HOLD_DOWN)):
        xs: list[float | None] = []
        ys: list[float | None] = []
        zs: list[float | None] = []
        for f in fix.items:
            if f.kind == kind:  # a post, or a staple's legs and bar; None breaks the line
                for x, y, z in [*f.outline(), (None, None, None)]:
                    xs.append(x)
                    ys.append(y)
                    zs.append(z)
        if kind == "hold-down" and not xs:
            continue
        traces.append(
            go.Scatter3d(
                x=xs,
                y=ys,
                z=zs,
                mode="lines",
                name=f"{kind}s",
                line={"color": color, "width": 10 if kind == "rod" else 6},
            )
        )
    weaves = [p for p in moves.phases if p.kind == "weave"]
    frames = []
    if weaves:
        a, b = np.asarray(weaves[-1].waypoints[0]), np.asarray(weaves[-1].waypoints[-1])
        traces.append(
            go.Scatter3d(
                x=[a[0]],
                y=[a[1]],
                z=[a[2]],
                mode="markers",
                name="tip",
                marker={"color": WEFT, "size": 7},
            )
        )
        for k, t in enumerate(np.linspace(0, 1, 30)):
            p = a + t * (b - a)
            frames.append(
                go.Frame(
                    name=str(k),
                    data=[go.Scatter3d(x=[p[0]], y=[p[1]], z=[p[2]])],
                    traces=[len(traces) - 1],
                )
            )
    fig = go.Figure(data=traces, frames=frames)
    fig.update_layout(  # no title of its own: the page's heading is the knot's name
        scene={
            "aspectmode": "data",
            "xaxis_title": "x (mm)",
            "yaxis_title": "y (mm)",
            "zaxis_title": "z (mm)",
            "camera": {"eye": {"x": 1.6, "y": 1.6, "z": 1.3}},  # back far enough to see it all
        },
        updatemenus=[
            {
                "type": "buttons",
                "x": 0,
                "y": 1.08,
                "xanchor": "left",  # above the scene, not over it
                "buttons": [
                    {
                        "label": "play the weft pass",
                        "method": "animate",
                        "args": [None, {"frame": {"duration": 80}, "fromcurrent": True}],
                    }
                ],
            }
        ],
        margin={"l": 0, "r": 0, "t": 40, "b": 0},
        legend={"orientation": "h", "y": 0},  # under the scene, not beside it
    )
    # a height of its own, the width of the page: in a div of no height plotly
    # drew past the bottom, clipped
    body = fig.to_html(
        include_plotlyjs=True,
        full_html=False,
        div_id="view3d",
        default_width="100%",
        default_height="min(75vh, 640px, 100vw)",  # square on a phone: the scene fits
        config={"responsive": True},
    )
    return "<!DOCTYPE html>" + _page(title, summary, moves).replace(_VIEW, body)


_VIEW = '<div id="knotloom-view"></div>'  # where plotly's own markup goes
_STYLE = (
    "body{font-family:sans-serif;margin:1em;max-width:60em}"
    "th{text-align:left;padding-right:1em;vertical-align:top}"
)


def _page(title: str, summary: Mapping[str, object], moves: MotionPlan) -> str:
    """The report's page around the 3D view, as an HTML tree: every text of
    the plan is escaped by ElementTree, none pasted into markup."""
    html = ET.Element("html")
    head = ET.SubElement(html, "head")
    ET.SubElement(head, "meta", charset="utf-8")
    ET.SubElement(head, "title").text = title
    ET.SubElement(head, "meta", name="viewport", content="width=device-width, initial-scale=1")
    ET.SubElement(head, "style").text = _STYLE
    page = ET.SubElement(html, "body")
    ET.SubElement(page, "h1").text = title
    table = ET.SubElement(page, "table")
    for key, value in summary.items():
        row = ET.SubElement(table, "tr")
        ET.SubElement(row, "th").text = str(key)
        ET.SubElement(row, "td").text = str(value)
    ET.SubElement(page, "div", id="knotloom-view")
    ET.SubElement(page, "h2").text = "Steps"
    steps = ET.SubElement(page, "ol")
    for p in moves.phases:
        said = SAYS[p.kind] + (f" (weaving sequence {p.sequence})" if p.sequence else "")
        ET.SubElement(steps, "li").text = said + (f": {p.note}" if p.note else "")
    script = ET.SubElement(page, "script")
    script.text = f"window.knotloom = {json.dumps({'phases': len(moves.phases)})};"
    return ET.tostring(html, encoding="unicode", method="html")
