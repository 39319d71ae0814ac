"""Show frames in a matplotlib window, for ``render_mode="human"``.

pyplot is imported only when the first frame is shown, so this module imports
without a display. With an interactive backend the viewer updates one figure
per frame and pauses ``1 / fps`` seconds (``plt.pause``) so the window stays
responsive. With a non-interactive backend (``MPLBACKEND=Agg``, e.g. in
tests or on a headless machine) it only draws the figure, never blocks and
never warns.

Typical use (what an env's ``render()`` does in human mode)::

    viewer = HumanViewer(fps=env.metadata["render_fps"])
    viewer.show(renderer.render(state))  # once per step
    viewer.close()
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import numpy as np

__all__ = ["HumanViewer"]


def _interactive_backend() -> bool:
    import matplotlib

    backend = str(matplotlib.get_backend()).lower()
    try:
        from matplotlib.backends import BackendFilter, backend_registry

        non_interactive = {b.lower() for b in backend_registry.list_builtin(BackendFilter.NON_INTERACTIVE)}
    except ImportError:  # pragma: no cover - matplotlib < 3.9
        from matplotlib import rcsetup

        non_interactive = {b.lower() for b in rcsetup.non_interactive_bk}  # type: ignore[attr-defined]
    return backend not in non_interactive


class HumanViewer:
    """A matplotlib window that shows one RGB frame after another.

    Args:
        title: Window title.
        fps: Frames per second: each :meth:`show` pauses ``1 / fps`` seconds
            with an interactive backend.

    Attributes:
        frames_shown: Number of frames shown so far.
    """

    def __init__(self, title: str = "auv_capture_v1", fps: float = 10.0) -> None:
        if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
            raise ValueError(f"fps must be a positive number, got {fps!r}")
        self.title = title
        self.fps = float(fps)
        self.frames_shown = 0
        self._fig: Any = None
        self._image: Any = None
        self._interactive = False
        self._closed = False

    @property
    def is_open(self) -> bool:
        """Whether a window is showing (False before the first frame, after :meth:`close` or once the user closed it)."""
        if self._fig is None:
            return False
        import matplotlib.pyplot as plt

        return bool(plt.fignum_exists(self._fig.number))

    def show(self, frame: np.ndarray) -> bool:
        """Show ``frame`` (``(H, W, 3)`` uint8) in the window, opening it on the first call.

        Returns:
            True if the frame was shown; False once the user has closed the
            window (later frames are dropped) or after :meth:`close`.

        Raises:
            ValueError: ``frame`` is not an ``(H, W, 3)`` or ``(H, W, 4)`` image.
        """
        arr = np.asarray(frame)
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise ValueError(f"frame must be an (H, W, 3) image, got shape {arr.shape}")
        if self._closed:
            return False
        import matplotlib.pyplot as plt

        if self._fig is None:
            self._interactive = _interactive_backend()
            h, w = arr.shape[:2]
            dpi = 100
            self._fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
            ax = self._fig.add_axes((0.0, 0.0, 1.0, 1.0))
            ax.set_axis_off()
            self._image = ax.imshow(arr, interpolation="nearest")
            manager = getattr(self._fig.canvas, "manager", None)
            if manager is not None:
                with contextlib.suppress(Exception):  # backends without window titles
                    manager.set_window_title(self.title)
        elif not plt.fignum_exists(self._fig.number):  # the user closed the window
            self._closed = True
            self._fig = self._image = None
            return False
        elif self._image.get_array().shape != arr.shape:  # a new frame size: draw it afresh
            ax = self._image.axes
            self._image.remove()
            self._image = ax.imshow(arr, interpolation="nearest")
        else:
            self._image.set_data(arr)
        if self._interactive:
            self._fig.canvas.draw_idle()
            plt.pause(1.0 / self.fps)
        else:
            self._fig.canvas.draw()
        self.frames_shown += 1
        return True

    def close(self) -> None:
        """Close the window; safe to call more than once, and after the user closed it."""
        self._closed = True
        fig, self._fig, self._image = self._fig, None, None
        if fig is None:
            return
        with contextlib.suppress(Exception):  # closing must never raise (the GUI may already be gone)
            import matplotlib.pyplot as plt

            plt.close(fig)

    def __enter__(self) -> HumanViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
