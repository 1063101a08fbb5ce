"""The sizes and shares a layout takes unless told otherwise.

Their own module, free of numpy and the drawing code, so the command line can
show them in its help without importing the layout stage.
"""

from __future__ import annotations

__all__ = ["DIAMETER_MM", "LEAD_OUT_SHARE", "MAX_SLOPE", "PITCH_MM", "ROD_DIAMETER_MM"]

DIAMETER_MM = 4.0
ROD_DIAMETER_MM = 10.0
# room for a rod between two strands, with a string's width to spare on each side
PITCH_MM = ROD_DIAMETER_MM + 4 * DIAMETER_MM + 4.0
#: The steepest a piece of the string may climb, rise over run, in the 3D shape.
MAX_SLOPE = 0.5

LEAD_OUT_SHARE = 0.06
"""A lead-out past the last crossing as a share of the string's length, above
the 3.6% a simulated pass stretched the string (and the few percent a braided
cord stretches under a hand's pull): the share measured above."""
