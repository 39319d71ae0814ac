"""Overlays: plain data that planners hand to the renderer, and its validation (numpy only, no matplotlib).

``render(..., overlays=[...])`` of
:class:`~auv_capture_env.render.frame.FrameRenderer` draws extra plain data
over the scene, in both the main view and the zoom inset; it is the hook for
planners (paths, waypoints, uncertainty ellipses, notes). The renderer never
imports a policy. Each overlay is a dict with a ``"kind"`` and the fields of
its kind (coordinates in workspace units):

=============  ================================================================
kind           required fields
=============  ================================================================
``points``     ``"xy"``: array-like ``(P, 2)``
``polyline``   ``"xy"``: array-like ``(P, 2)``, drawn as one connected line
``ellipse``    ``"center"`` ``(2,)``, ``"width"``, ``"height"`` (full axes);
               optional ``"angle_deg"`` (counter-clockwise, default 0)
``circle``     ``"center"`` ``(2,)``, ``"radius"``
``text``       ``"xy"`` ``(2,)``, ``"text"`` (str); optional ``"fontsize"``
=============  ================================================================

Optional fields of every kind: ``"color"`` (any matplotlib colour),
``"agent"`` (int: use that AUV's colour when ``"color"`` is not given),
``"label"`` (str: adds a legend entry, once per distinct label; ignored for
text), ``"alpha"`` (0..1), ``"linestyle"`` (``"-"``, ``"--"``, ``":"`` ...),
``"marker"`` (``points`` default ``"o"``, ``polyline`` default none),
``"linewidth"``, and ``"fill"`` (bool, ellipse and circle; default False).
An unknown kind, an unknown field or a malformed value raises
:class:`ValueError` naming it. Example::

    overlays = [
        {"kind": "polyline", "xy": path, "agent": 0, "label": "planned path"},
        {"kind": "points", "xy": waypoints, "agent": 0, "marker": "x"},
        {"kind": "ellipse", "center": (150, 150), "width": 12, "height": 6, "angle_deg": 30},
        {"kind": "text", "xy": (20, 280), "text": "replanning"},
    ]

:func:`validate_overlays` does the checking; an env validates overlays when
they are set, before anything is drawn, and the renderer draws the checked
copies.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["OVERLAY_KINDS", "validate_overlays"]

OVERLAY_KINDS = ("points", "polyline", "ellipse", "circle", "text")
_REQUIRED = {
    "points": ("xy",),
    "polyline": ("xy",),
    "ellipse": ("center", "width", "height"),
    "circle": ("center", "radius"),
    "text": ("xy", "text"),
}
_COMMON = ("kind", "color", "label", "alpha", "linestyle", "marker", "agent", "linewidth")
_EXTRA = {"points": (), "polyline": (), "ellipse": ("angle_deg", "fill"), "circle": ("fill",), "text": ("fontsize",)}


def _as_xy(value: Any, name: str, where: str, single: bool) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{where}: {name!r} must be numbers, got {value!r}") from None
    if single:
        if arr.shape != (2,):
            raise ValueError(f"{where}: {name!r} must be one point (x, y), got shape {arr.shape}")
    elif arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] == 0:
        raise ValueError(f"{where}: {name!r} must be an array of shape (P, 2) with P >= 1, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{where}: {name!r} must be finite")
    return arr


def _as_length(value: Any, name: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{where}: {name!r} must be a number, got {value!r}")
    if not math.isfinite(float(value)) or float(value) < 0:
        raise ValueError(f"{where}: {name!r} must be finite and >= 0, got {value!r}")
    return float(value)


def validate_overlays(overlays: Sequence[Mapping[str, Any]] | None) -> list[dict[str, Any]]:
    """Check overlays and return normalized copies (coordinates as float arrays).

    Args:
        overlays: Overlay dicts as described in the module docstring, or ``None``.

    Returns:
        One new dict per overlay.

    Raises:
        ValueError: An unknown kind or field, a missing field or a malformed value.
    """
    if overlays is None:
        return []
    if isinstance(overlays, Mapping):
        raise ValueError("overlays must be a list of dicts, got a single dict")
    out: list[dict[str, Any]] = []
    for i, overlay in enumerate(overlays):
        where = f"overlay {i}"
        if not isinstance(overlay, Mapping):
            raise ValueError(f"{where} must be a dict, got {type(overlay).__name__}")
        kind = overlay.get("kind")
        if kind not in _REQUIRED:
            raise ValueError(f"{where}: unknown overlay kind {kind!r}; kinds are {list(OVERLAY_KINDS)}")
        where = f"overlay {i} ({kind})"
        allowed = (*_COMMON, *_REQUIRED[kind], *_EXTRA[kind])
        unknown = [k for k in overlay if k not in allowed]
        if unknown:
            raise ValueError(f"{where}: unknown fields {unknown}; allowed fields are {list(allowed)}")
        missing = [k for k in _REQUIRED[kind] if k not in overlay]
        if missing:
            raise ValueError(f"{where}: missing fields {missing}")
        ov = dict(overlay)
        if kind in ("points", "polyline"):
            ov["xy"] = _as_xy(overlay["xy"], "xy", where, single=False)
        elif kind == "text":
            ov["xy"] = _as_xy(overlay["xy"], "xy", where, single=True)
            if not isinstance(overlay["text"], str):
                raise ValueError(f"{where}: 'text' must be a str, got {type(overlay['text']).__name__}")
        else:
            ov["center"] = _as_xy(overlay["center"], "center", where, single=True)
            names = ("radius",) if kind == "circle" else ("width", "height")
            for name in names:
                ov[name] = _as_length(overlay[name], name, where)
            if "angle_deg" in overlay:
                angle = overlay["angle_deg"]
                if isinstance(angle, bool) or not isinstance(angle, (int, float, np.integer, np.floating)):
                    raise ValueError(f"{where}: 'angle_deg' must be a number, got {angle!r}")
        agent = overlay.get("agent")
        if agent is not None and (isinstance(agent, bool) or not isinstance(agent, (int, np.integer)) or agent < 0):
            raise ValueError(f"{where}: 'agent' must be a non-negative int, got {agent!r}")
        alpha = overlay.get("alpha")
        if alpha is not None and not (isinstance(alpha, (int, float, np.floating)) and 0 <= float(alpha) <= 1):
            raise ValueError(f"{where}: 'alpha' must be in [0, 1], got {alpha!r}")
        label = overlay.get("label")
        if label is not None and not isinstance(label, str):
            raise ValueError(f"{where}: 'label' must be a str, got {type(label).__name__}")
        out.append(ov)
    return out
