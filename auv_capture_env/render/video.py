"""Write frames as a GIF or MP4, and the final state of an episode as a PNG.

imageio (a core dependency) writes both video formats: GIFs through Pillow,
MP4s (H.264) through its ffmpeg plugin, which needs the optional
``imageio-ffmpeg`` package (``pip install imageio-ffmpeg``, or the ``video``
extra). A tqdm progress bar is shown while writing when tqdm is installed.
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auv_capture_env.core.files import atomic_path
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState

__all__ = ["IMAGE_EXTENSIONS", "VIDEO_EXTENSIONS", "save_trajectory_plot", "save_video"]

VIDEO_EXTENSIONS = (".gif", ".mp4")
IMAGE_EXTENSIONS = (".png",)


def _suffix(path: str | Path, allowed: tuple[str, ...], what: str) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in allowed:
        names = " or ".join(allowed)
        raise ValueError(f"{what} path must end in {names}, got {str(path)!r}")
    return suffix


def _check_frames(frames: Iterable[np.ndarray]) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for i, frame in enumerate(frames):
        arr = np.asarray(frame)
        if arr.ndim != 3 or arr.shape[2] != 3 or arr.dtype != np.uint8:
            raise ValueError(f"frame {i} must be an (H, W, 3) uint8 array, got shape {arr.shape} dtype {arr.dtype}")
        if out and arr.shape != out[0].shape:
            raise ValueError(f"frame {i} has shape {arr.shape}, frame 0 has {out[0].shape}: all frames need one size")
        out.append(arr)
    if not out:
        raise ValueError("no frames to write")
    return out


def _progress(frames: list[np.ndarray], path: Path, enabled: bool) -> Iterable[np.ndarray]:
    if not enabled:
        return frames
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return frames
    return tqdm(frames, desc=f"writing {path.name}", unit="frame", leave=False)


def save_video(frames: Iterable[np.ndarray], path: str | Path, fps: float = 10, *, progress: bool = True) -> Path:
    """Write RGB frames to a looping GIF or an MP4.

    Args:
        frames: ``(H, W, 3)`` uint8 frames, all of one size (e.g.
            ``run_episode(..., render=True)["frames"]``).
        path: Output file ending in ``.gif`` (loops forever) or ``.mp4``
            (H.264, needs ``imageio-ffmpeg``); parent folders are created.
        fps: Frames per second.
        progress: Show a tqdm progress bar (when tqdm is installed).

    Returns:
        The written path.

    Raises:
        ValueError: Another extension, a non-positive ``fps``, no frames, or
            frames that are not ``(H, W, 3)`` uint8 of one size.
        ImportError: ``.mp4`` without ``imageio-ffmpeg``.
    """
    path = Path(path)
    suffix = _suffix(path, VIDEO_EXTENSIONS, "video")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    if suffix == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError as exc:
            raise ImportError(
                "writing .mp4 needs the imageio ffmpeg plugin: pip install imageio-ffmpeg (or write a .gif)"
            ) from exc
    checked = _check_frames(frames)
    path.parent.mkdir(parents=True, exist_ok=True)
    import imageio.v3 as iio

    with atomic_path(path) as partial:  # renamed onto path only once the file is whole
        if suffix == ".gif":
            # Pillow keeps the frames until the file closes, then writes them as one animation: into memory
            # first, so that a failed write to disk is one OSError (not a second one from the plugin's __del__).
            encoded = io.BytesIO()
            with iio.imopen(encoded, "w", plugin="pillow", extension=".gif") as file:
                for frame in _progress(checked, path, progress):
                    file.write(frame, is_batch=False, duration=1000.0 / fps, loop=0)  # type: ignore[call-arg]
            partial.write_bytes(encoded.getvalue())
        else:
            import imageio.v2 as iio2

            # H.264 in yuv420p needs even sizes: pad an odd row or column instead of letting ffmpeg rescale.
            h, w = checked[0].shape[:2]
            pad = ((0, h % 2), (0, w % 2), (0, 0))
            writer = iio2.get_writer(
                partial, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p", macro_block_size=1
            )
            try:
                for frame in _progress(checked, path, progress):
                    writer.append_data(np.pad(frame, pad, mode="edge") if (h % 2 or w % 2) else frame)
            finally:
                writer.close()
    return path


def save_trajectory_plot(
    state: WorldState | Sequence[WorldState],
    config: EnvConfig,
    path: str | Path,
    world: int = 0,
    overlays: Sequence[Mapping[str, Any]] | None = None,
    title: str | None = None,
    *,
    size_px: int = 800,
    renderer: Any = None,
) -> Path:
    """Write a PNG of the final state with the full trajectories.

    Trajectories come from the states given: pass the episode's states in
    order (``[state_at_reset, state_after_step_1, ...]``, e.g. collected with
    ``env.world_state.copy()``), or one final state together with the
    ``renderer`` that saw the episode (its remembered trajectories are used).
    A single state without a renderer shows the final poses only.

    Args:
        state: The final state, or every state of the episode in order.
        config: The config the states come from.
        path: Output file ending in ``.png``; parent folders are created.
        world: World to draw.
        overlays: Extra plain data to draw (see :mod:`auv_capture_env.render.overlays`).
        title: An extra first title line, e.g. the policy and seed.
        size_px: Image height in pixels (used when no ``renderer`` is given).
        renderer: A :class:`~auv_capture_env.render.frame.FrameRenderer` to
            draw with (and whose history to use) instead of a new one.

    Returns:
        The written path.

    Raises:
        ValueError: Another extension, an empty state sequence, or a malformed overlay.
    """
    from auv_capture_env.render.frame import FrameRenderer

    path = Path(path)
    _suffix(path, IMAGE_EXTENSIONS, "trajectory plot")
    states = [state] if isinstance(state, WorldState) else list(state)
    if not states:
        raise ValueError("no states to plot")
    if renderer is None:
        # Full trails of the moving obstacles too: the plot tells the whole episode.
        renderer = FrameRenderer(config, size_px=size_px, trail_length=None)
    for earlier in states[:-1]:
        renderer.record(earlier, world)
    frame = renderer.render(states[-1], world=world, overlays=overlays, title=title)
    path.parent.mkdir(parents=True, exist_ok=True)
    import imageio.v3 as iio

    with atomic_path(path) as partial:
        iio.imwrite(partial, frame, extension=".png")
    return path
