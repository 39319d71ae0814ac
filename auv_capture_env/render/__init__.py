"""Rendering, isolated from the core; matplotlib is imported only when a frame is drawn.

* :class:`~auv_capture_env.render.frame.FrameRenderer`: RGB frames of a world
  state, with an overlay hook for planners (the schema and its check,
  :func:`~auv_capture_env.render.overlays.validate_overlays`, are in
  :mod:`auv_capture_env.render.overlays`; colours in
  :mod:`auv_capture_env.render.style`).
* :func:`~auv_capture_env.render.video.save_video`: frames to a looping GIF or an MP4.
* :func:`~auv_capture_env.render.video.save_trajectory_plot`: the final state
  and full trajectories as a PNG.
* :class:`~auv_capture_env.render.human.HumanViewer`: frames in a matplotlib
  window (``render_mode="human"``).

Importing this package imports numpy and the core only.
"""

from auv_capture_env.render.frame import FrameRenderer
from auv_capture_env.render.human import HumanViewer
from auv_capture_env.render.overlays import OVERLAY_KINDS, validate_overlays
from auv_capture_env.render.style import auv_colour
from auv_capture_env.render.video import save_trajectory_plot, save_video

__all__ = [
    "OVERLAY_KINDS",
    "FrameRenderer",
    "HumanViewer",
    "auv_colour",
    "save_trajectory_plot",
    "save_video",
    "validate_overlays",
]
