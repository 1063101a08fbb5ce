"""Pictures a person can follow: the layout as SVG, step panels, a 3D view, the
pinboard template and the interactive report."""

from knotloom.pictures.figures import (
    FrameWriter,
    Panel,
    panels,
    untangle_panels,
    view3d,
    write_centreline,
    write_panels,
)
from knotloom.pictures.pinboard import pinboard_pages, write_pinboard
from knotloom.pictures.report import report_html
from knotloom.pictures.svg import layout_svg

__all__ = [
    "FrameWriter",
    "Panel",
    "layout_svg",
    "panels",
    "pinboard_pages",
    "report_html",
    "untangle_panels",
    "view3d",
    "write_centreline",
    "write_panels",
    "write_pinboard",
]
