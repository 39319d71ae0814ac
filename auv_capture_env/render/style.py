"""How frames look: the colours of the scene and of each AUV, and the frame's layout (no matplotlib).

Shared by :class:`~auv_capture_env.render.frame.FrameRenderer` and the
diagnostics plots (:mod:`auv_capture_env.render.diagnostics`), so that an AUV
has one colour everywhere; :func:`auv_colour` is also the colour of an overlay
with ``"agent": index``.
"""

from __future__ import annotations

__all__ = [
    "AUV_COLOURS",
    "BOTTOM",
    "CAPTURE",
    "CURRENT_AT_AUV",
    "FIELD",
    "GAP",
    "LEFT",
    "MAIN_HEIGHT",
    "MOVING",
    "MOVING_EDGE",
    "PANEL",
    "RIGHT",
    "SCRAPPED",
    "STATIC",
    "STEADY_CURRENTS",
    "TARGET",
    "TRAIL_DOTS",
    "WATER",
    "auv_colour",
]

# No red (target), orange (moving obstacles), green (capture points) or grey (static obstacles).
AUV_COLOURS = (
    "#1f77b4",
    "#9467bd",
    "#17becf",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#393b79",
    "#7b4173",
    "#3182bd",
    "#637939",
    "#843c39",
    "#5254a3",
    "#6baed6",
    "#a55194",
    "#8ca252",
    "#ce6dbd",
)
WATER = "#eaf3fb"
STATIC = "#5a5a5a"
MOVING = "#f0a020"
MOVING_EDGE = "#a86d00"
TARGET = "#c00000"
CAPTURE = "#2ca02c"
FIELD = "#a9c1da"
CURRENT_AT_AUV = "#0b2e59"
SCRAPPED = "#6e6e6e"

TRAIL_DOTS = 8  # moving obstacle trails: dots on the last this many positions

# Current fields that do not change with time within an episode (drawn once into the background).
STEADY_CURRENTS = ("none", "uniform", "vortex")

# Layout, in units of the frame height.
LEFT = 0.075
BOTTOM = 0.065
MAIN_HEIGHT = 0.85
GAP = 0.06
PANEL = 0.50
RIGHT = 0.02


def auv_colour(index: int) -> str:
    """Colour of AUV ``index`` in frames (and in overlays with ``"agent": index``)."""
    return AUV_COLOURS[int(index) % len(AUV_COLOURS)]
