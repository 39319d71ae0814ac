"""The renderer: frames, overlays, trails, videos, trajectory plots and the human viewer."""

from __future__ import annotations

import os
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest
from helpers import SMALL, make_env, merge

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.step import Simulator
from auv_capture_env.render import (
    OVERLAY_KINDS,
    FrameRenderer,
    save_trajectory_plot,
    save_video,
    validate_overlays,
)

ROOT = Path(__file__).resolve().parents[1]
SIZE = 160  # small frames keep the tests fast

OVERLAYS = {
    "points": {"kind": "points", "xy": [[60.0, 60.0], [90.0, 200.0]], "agent": 1, "label": "waypoints"},
    "polyline": {"kind": "polyline", "xy": np.array([[20.0, 20.0], [150.0, 100.0], [280.0, 40.0]]), "color": "m"},
    "ellipse": {"kind": "ellipse", "center": (220.0, 220.0), "width": 40.0, "height": 15.0, "angle_deg": 30},
    "circle": {"kind": "circle", "center": (60.0, 240.0), "radius": 20.0, "fill": True, "alpha": 0.5},
    "text": {"kind": "text", "xy": (150.0, 280.0), "text": "PLAN", "fontsize": 12},
}


def step_env(env, n=1, action=(1.0, 0.3)):
    for _ in range(n):
        env.step({a: np.array(action, np.float32) for a in env.agents})


@pytest.fixture
def env():
    e = make_env(SMALL)
    e.reset(seed=3)
    yield e
    e.close()


@pytest.fixture
def renderer(env):
    r = FrameRenderer(env.config, size_px=SIZE)
    yield r
    r.close()


# --------------------------------------------------------------------- frames
def test_frame_shape_dtype_and_content(env, renderer):
    frame = renderer.render(env.world_state)
    assert frame.shape == renderer.shape
    assert frame.shape[0] == SIZE and frame.shape[1] > frame.shape[0], "wider than tall: legend and zoom on the right"
    assert frame.shape[0] % 2 == 0 and frame.shape[1] % 2 == 0
    assert frame.dtype == np.uint8 and frame.flags.c_contiguous
    assert frame.std() > 5.0, "a frame must not be a constant colour"


@pytest.mark.parametrize("size", [64, 101, 333])
def test_frame_size_follows_size_px(env, size):
    r = FrameRenderer(env.config, size_px=size, inset=size > 100)
    frame = r.render(env.world_state)
    assert frame.shape == r.shape and frame.shape[0] == size + size % 2


def test_bad_renderer_arguments(env):
    with pytest.raises(ValueError, match="size_px"):
        FrameRenderer(env.config, size_px=10)
    with pytest.raises(ValueError, match="influence_margin"):
        FrameRenderer(env.config, influence_margin=-1.0)
    with pytest.raises(ValueError, match="trail_length"):
        FrameRenderer(env.config, trail_length=0)


def test_frames_change_over_a_rollout(env, renderer):
    first = renderer.render(env.world_state)
    step_env(env, 4)
    later = renderer.render(env.world_state)
    assert later.shape == first.shape
    assert not np.array_equal(first, later), "the frame must change when the AUVs move"


def test_env_render_keeps_working(small_config):
    env = make_env(small_config, render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    env.close()
    env.close()


def test_every_current_kind_draws():
    for kind in ("none", "uniform", "piecewise", "vortex", "double_gyre"):
        cfg = config_from_dict(merge(SMALL, {"current": {"kind": kind}}))
        state = Simulator(cfg).reset(np.random.default_rng(0), 1)
        frame = FrameRenderer(cfg, size_px=SIZE).render(state)
        assert frame.shape[0] == SIZE and frame.std() > 5.0, kind


def test_world_index_of_a_batch():
    cfg = config_from_dict(SMALL)
    state = Simulator(cfg).reset(np.random.default_rng(0), 2)
    r = FrameRenderer(cfg, size_px=SIZE)
    f0, f1 = r.render(state, world=0), r.render(state, world=1)
    assert not np.array_equal(f0, f1), "two worlds with different layouts draw differently"
    assert r.trajectory(0).shape == (1, cfg.auv.count, 2) and r.trajectory(1).shape == (1, cfg.auv.count, 2)
    with pytest.raises(IndexError, match="world 2"):
        r.render(state, world=2)


@pytest.mark.parametrize(
    "sections",
    [{}, {"current": {"kind": "double_gyre"}, "target": {"motion": "random_walk"}}],
    ids=["steady", "time_varying"],
)
def test_blitted_frame_matches_a_full_redraw(sections):
    # The background (legend, axes, static obstacles, a steady current) is drawn once and blitted;
    # the result must be what matplotlib draws from scratch (a few antialiased pixels of slack).
    env = make_env(SMALL, sections)
    env.reset(seed=3)
    r = FrameRenderer(env.config, size_px=240)
    for _ in range(3):
        step_env(env, 2)
        frame = r.render(env.world_state, overlays=[OVERLAYS["circle"]])
    r._canvas.draw()
    full = np.asarray(r._canvas.buffer_rgba())[: frame.shape[0], : frame.shape[1], :3]
    assert (np.abs(frame.astype(int) - full).max(axis=2) > 0).sum() <= 8


# ------------------------------------------------------------------ overlays
@pytest.mark.parametrize("kind", OVERLAY_KINDS)
def test_each_overlay_kind_draws(env, renderer, kind):
    plain = renderer.render(env.world_state)
    with_overlay = renderer.render(env.world_state, overlays=[OVERLAYS[kind]])
    assert with_overlay.shape == plain.shape
    assert not np.array_equal(plain, with_overlay), f"overlay {kind} drew nothing"
    # Drawing the same state again without the overlay gives the plain frame back.
    assert np.array_equal(renderer.render(env.world_state), plain)


def test_all_overlays_together_and_validation_normalizes(env, renderer):
    frame = renderer.render(env.world_state, overlays=list(OVERLAYS.values()), title="planner: demo")
    assert frame.shape == renderer.shape
    checked = validate_overlays(list(OVERLAYS.values()))
    assert checked[0]["xy"].dtype == np.float64 and checked[0]["xy"].shape == (2, 2)
    assert validate_overlays(None) == []


@pytest.mark.parametrize(
    ("overlay", "match"),
    [
        ({"kind": "blob", "xy": [[0, 0]]}, "'blob'"),
        ({"xy": [[0, 0]]}, "unknown overlay kind None"),
        ({"kind": "points", "xy": [[0, 0]], "colour": "r"}, "colour"),
        ({"kind": "circle", "center": (1, 2)}, "radius"),
        ({"kind": "points", "xy": [1, 2, 3]}, r"\(P, 2\)"),
        ({"kind": "ellipse", "center": (1, 2), "width": -1, "height": 2}, "width"),
        ({"kind": "text", "xy": (1, 2), "text": 5}, "text"),
        ({"kind": "points", "xy": [[0, 0]], "agent": -1}, "agent"),
        ({"kind": "points", "xy": [[np.nan, 0]]}, "finite"),
    ],
)
def test_bad_overlays_raise(env, renderer, overlay, match):
    with pytest.raises(ValueError, match=match):
        renderer.render(env.world_state, overlays=[overlay])


def test_overlays_must_be_a_list(env, renderer):
    with pytest.raises(ValueError, match="list"):
        renderer.render(env.world_state, overlays=OVERLAYS["points"])


# -------------------------------------------------------------------- trails
def test_trails_grow_and_reset_on_a_new_episode(env):
    r = FrameRenderer(env.config, size_px=SIZE, trail_length=3)
    r.render(env.world_state)
    for _ in range(5):
        step_env(env)
        r.record(env.world_state)  # remembered without drawing
    r.render(env.world_state)  # same t again: replaces, does not append
    n = env.config.auv.count
    assert r.trajectory().shape == (6, n, 2)
    assert r.moving_trail().shape == (3, 2, 2), "moving obstacle trails keep the last trail_length positions"
    env.reset(seed=4)  # t back to 0
    r.render(env.world_state)
    assert r.trajectory().shape == (1, n, 2)
    assert r.moving_trail().shape[0] == 1
    step_env(env, 2)
    r.render(env.world_state)
    assert r.trajectory().shape == (2, n, 2)
    later = r.trajectory()
    env.reset(seed=4)
    step_env(env, 1)  # t went back from 2 to 1: a new episode too
    r.render(env.world_state)
    assert r.trajectory().shape == (1, n, 2)
    assert not np.array_equal(r.trajectory()[0], later[-1])
    r.reset()
    assert r.trajectory().shape[0] == 0


def test_scrapped_auvs_are_drawn(env, renderer):
    step_env(env, 2)
    state = env.world_state.copy()
    alive = renderer.render(state)
    state.auvs.alive = state.auvs.alive.copy()
    state.auvs.alive[0, 0] = False
    scrapped = renderer.render(state)
    assert not np.array_equal(alive, scrapped)
    dark = lambda f: int((f.max(axis=2) < 40).sum())  # noqa: E731 - the black cross of a wreck
    assert dark(scrapped) > dark(alive)


# --------------------------------------------------------------------- files
def _frames(env, n=3, size=120):
    r = FrameRenderer(env.config, size_px=size)
    frames = [r.render(env.world_state)]
    for _ in range(n - 1):
        step_env(env, 2)
        frames.append(r.render(env.world_state))
    return frames


def test_gif_has_every_frame_and_loops(env, tmp_path):
    iio = pytest.importorskip("imageio.v3")
    frames = _frames(env)
    path = save_video(frames, tmp_path / "sub" / "episode.gif", fps=5)
    assert path.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    back = iio.imread(path, index=None)
    assert back.shape[0] == len(frames) > 1 and back.shape[1:3] == frames[0].shape[:2]
    meta = iio.immeta(path, index=0)
    assert meta.get("loop") == 0 and meta.get("duration") == pytest.approx(200, abs=10)


def test_video_progress_bar_is_optional(env, tmp_path, monkeypatch):
    frames = _frames(env, n=2, size=80)
    seen = []
    fake = types.ModuleType("tqdm.auto")

    def tqdm(iterable, **kwargs):
        seen.append(kwargs)
        return iterable

    fake.tqdm = tqdm
    monkeypatch.setitem(sys.modules, "tqdm.auto", fake)
    save_video(frames, tmp_path / "a.gif")
    assert seen and "desc" in seen[0]
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)  # tqdm not installed
    monkeypatch.setitem(sys.modules, "tqdm", None)
    assert save_video(frames, tmp_path / "b.gif").stat().st_size > 0


def test_mp4_needs_imageio_ffmpeg(env, tmp_path, monkeypatch):
    frames = _frames(env, n=2, size=80)
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(ImportError, match="pip install imageio-ffmpeg"):
        save_video(frames, tmp_path / "a.mp4")
    assert not (tmp_path / "a.mp4").exists()


def test_mp4_is_written_when_ffmpeg_is_there(env, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    iio = pytest.importorskip("imageio.v3")
    frames = _frames(env, n=3, size=80)
    path = save_video(frames, tmp_path / "a.mp4", fps=10)
    back = iio.imread(path, index=None, plugin="FFMPEG")
    assert back.shape[0] == 3 and back.shape[1:3] == frames[0].shape[:2]


def test_video_rejects_bad_input(tmp_path):
    good = np.zeros((8, 10, 3), np.uint8)
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        save_video([good], tmp_path / "a.avi")
    with pytest.raises(ValueError, match="no frames"):
        save_video([], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="one size"):
        save_video([good, np.zeros((8, 12, 3), np.uint8)], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="uint8"):
        save_video([good.astype(np.float32)], tmp_path / "a.gif")
    with pytest.raises(ValueError, match="fps"):
        save_video([good], tmp_path / "a.gif", fps=0)


def test_trajectory_plot(env, tmp_path):
    iio = pytest.importorskip("imageio.v3")
    states = [env.world_state.copy()]
    for _ in range(6):
        step_env(env)
        states.append(env.world_state.copy())
    path = save_trajectory_plot(
        states, env.config, tmp_path / "plots" / "traj.png", overlays=[OVERLAYS["polyline"]], title="demo", size_px=200
    )
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = iio.imread(path)
    assert image.shape[0] == 200 and image.shape[2] in (3, 4)
    # One final state with the renderer that saw the episode works too.
    r = FrameRenderer(env.config, size_px=SIZE)
    for s in states:
        r.record(s)
    save_trajectory_plot(states[-1], env.config, tmp_path / "again.png", renderer=r)
    assert r.trajectory().shape[0] == len(states)
    with pytest.raises(ValueError, match=r"\.png"):
        save_trajectory_plot(states, env.config, tmp_path / "traj.jpg")
    with pytest.raises(ValueError, match="no states"):
        save_trajectory_plot([], env.config, tmp_path / "empty.png")


# --------------------------------------------------------------- the viewer
_VIEWER_SCRIPT = """
import sys
import auv_capture_env.render
from auv_capture_env.render.human import HumanViewer
assert "matplotlib" not in sys.modules, "importing the render package must not import matplotlib"
import numpy as np
viewer = HumanViewer(title="test", fps=1000)
rng = np.random.default_rng(0)
for _ in range(3):
    assert viewer.show(rng.integers(0, 255, (40, 60, 3), dtype=np.uint8))
assert viewer.show(np.zeros((30, 50, 3), np.uint8))  # a new size
assert viewer.is_open and viewer.frames_shown == 4
import matplotlib
print("backend", matplotlib.get_backend())
viewer.close()
viewer.close()
assert not viewer.is_open and not viewer.show(np.zeros((30, 50, 3), np.uint8))
with HumanViewer() as v:
    v.show(np.zeros((10, 10, 3), np.uint8))
print("ok")
"""


def test_human_viewer_under_agg():
    env = dict(os.environ, MPLBACKEND="Agg")
    env.pop("DISPLAY", None)
    proc = subprocess.run(
        [sys.executable, "-W", "error::UserWarning", "-c", _VIEWER_SCRIPT],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
        env=env,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "backend agg" in proc.stdout.lower() and proc.stdout.strip().endswith("ok")


def test_human_viewer_rejects_bad_input():
    from auv_capture_env.render import HumanViewer

    with pytest.raises(ValueError, match="fps"):
        HumanViewer(fps=0)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        HumanViewer().show(np.zeros((4, 4)))
