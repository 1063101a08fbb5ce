"""Pictures a person can follow: the layout and the step panels as SVG (fast,
rasterised to PNG only when asked), and with matplotlib and plotly a 3D view,
the pinboard template and the interactive report.

The matplotlib and plotly pictures load on first use (PEP 562), so drawing the
SVG pictures imports neither.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from knotloom.lazy import lazy
from knotloom.pictures.canvas import Canvas, to_png
from knotloom.pictures.steps import StepPanel, step_panels, untangle_panels
from knotloom.pictures.svg import layout_svg

if TYPE_CHECKING:
    from knotloom.pictures.figures import FrameWriter, view3d, write_centreline
    from knotloom.pictures.pinboard import pinboard_pages, write_pinboard
    from knotloom.pictures.report import report_html

__all__ = [
    "Canvas",
    "FrameWriter",
    "StepPanel",
    "layout_svg",
    "pinboard_pages",
    "report_html",
    "step_panels",
    "to_png",
    "untangle_panels",
    "view3d",
    "write_centreline",
    "write_pinboard",
]

_HOME = {
    "FrameWriter": "knotloom.pictures.figures",
    "view3d": "knotloom.pictures.figures",
    "write_centreline": "knotloom.pictures.figures",
    "pinboard_pages": "knotloom.pictures.pinboard",
    "write_pinboard": "knotloom.pictures.pinboard",
    "report_html": "knotloom.pictures.report",
}

__getattr__ = lazy(__name__, _HOME, globals())
