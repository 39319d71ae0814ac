"""Shipped scenarios, scenario files, layout checks and the reachability check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.layout import check_layout, reachable, start_poses
from auv_capture_env.core.params import ConfigError
from auv_capture_env.scenarios import ScenarioError, list_scenarios, load_scenario, scenario_path

PAPER = ("paper_no_current", "paper_static_current", "paper_dynamic_current", "paper_comparison")
SUITES = ("random_easy", "random_medium", "random_hard", "random_crossing")
BESIDE = ("paper_no_current_beside", "paper_static_current_beside", "paper_dynamic_current_beside")


def test_every_named_scenario_is_shipped_with_a_description():
    names = list_scenarios()
    for name in (*PAPER, *SUITES, *BESIDE, "paper_default"):
        assert name in names
        assert names[name], f"{name} has no description"


@pytest.mark.parametrize("name", [*PAPER, *SUITES])
def test_scenarios_pass_the_parallel_api_test(name):
    env = auv_capture_v1.parallel_env(scenario=name, max_steps=40)
    parallel_api_test(env, num_cycles=40)


@pytest.mark.parametrize("name", [*PAPER, *SUITES])
def test_scenarios_render(name):
    env = auv_capture_v1.parallel_env(scenario=name, render_mode="rgb_array", max_steps=5)
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0
    env.close()


def test_paper_scenarios_follow_the_paper_where_it_is_clear():
    for name in PAPER:
        cfg = load_scenario(name)
        assert (cfg.workspace.width, cfg.workspace.height) == (300.0, 300.0)
        assert cfg.target.position == (150.0, 150.0) and cfg.target.motion == "static"
        assert cfg.capture.radius == 10.0 and cfg.capture.occupy_distance == 3.0
        assert cfg.auv.turn_radius == 10.0
    assert load_scenario("paper_no_current").current.kind == "none"
    static = load_scenario("paper_static_current").current
    assert static.kind == "uniform" and static.magnitude == 2.0 and math.isclose(static.angle, math.pi / 6)
    dynamic = load_scenario("paper_dynamic_current").current
    assert dynamic.kind == "piecewise" and dynamic.update_interval == 3
    # Table 2: the crossers of AUV 1 and AUV 4 move at about 14 and 7 per step.
    speeds = sorted(o.speed for o in load_scenario("paper_no_current").moving_obstacles.obstacles or ())
    assert any(abs(s - 14.14) < 0.5 for s in speeds) and any(abs(s - 7.07) < 0.5 for s in speeds)
    comparison = load_scenario("paper_comparison")
    assert comparison.auv.count == 1 and comparison.moving_obstacles.num_obstacles == 0


def test_paper_layouts_block_every_straight_line():
    """The obstacle groups force detours (Table 3 has sub-targets for every AUV)."""
    cfg = load_scenario("paper_no_current")
    circles = np.asarray(cfg.static_obstacles.circles)
    starts = start_poses(cfg)
    goals = [(140, 150), (160, 150), (150, 140), (150, 160)]  # Table 3's final red nodes
    for (sx, sy, _), (gx, gy) in zip(starts, goals, strict=True):
        d = np.array([gx - sx, gy - sy])
        t = np.clip(((circles[:, :2] - (sx, sy)) @ d) / (d @ d), 0, 1)
        closest = np.array([sx, sy]) + t[:, None] * d
        assert (np.hypot(*(closest - circles[:, :2]).T) < circles[:, 2]).any()


def test_random_suites_draw_new_reachable_layouts_per_seed():
    env = auv_capture_v1.parallel_env(scenario="random_hard")
    layouts = []
    for seed in range(3):
        env.reset(seed=seed)
        s = env.world_state.static_obstacles
        layouts.append(s.x.copy())
        c, a = env.world_state.capture, env.world_state.auvs
        assert reachable(env.config, s.x, s.y, s.radius, a.x, a.y, c.x, c.y).all()
    assert not np.array_equal(layouts[0], layouts[1])


def test_reachable_detects_a_walled_in_target():
    cfg = config_from_dict(static_obstacles={"count": 0}, moving_obstacles={"count": 0})
    angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ox, oy = 150 + 30 * np.cos(angles), 150 + 30 * np.sin(angles)
    r = np.full(24, 6.0)
    sx, sy = np.array([[10.0]]), np.array([[10.0]])
    gx, gy = np.array([[160.0]]), np.array([[150.0]])
    assert not reachable(cfg, ox[None], oy[None], r[None], sx, sy, gx, gy)[0]
    # Opening a gap in the ring makes it solvable.
    keep = np.abs(angles - np.pi) > 0.4
    assert reachable(cfg, ox[None, keep], oy[None, keep], r[None, keep], sx, sy, gx, gy)[0]


def test_unsolvable_random_layouts_are_redrawn():
    env = auv_capture_v1.parallel_env(
        static_obstacles={"count": 120, "radius_range": [8.0, 16.0], "clearance": 4.0, "ensure_reachable": True},
        moving_obstacles={"count": 0},
    )
    for seed in range(3):
        env.reset(seed=seed)
        s, a, c = env.world_state.static_obstacles, env.world_state.auvs, env.world_state.capture
        assert reachable(env.config, s.x, s.y, s.radius, a.x, a.y, c.x, c.y).all()


def test_scenario_file_with_overrides(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text("description: mine\nauv: {count: 5}\ncurrent: {kind: none}\n")
    env = auv_capture_v1.parallel_env(scenario=str(path), max_steps=30, auv={"max_speed": 4.0})
    assert env.config.auv.count == 5 and env.config.auv.max_speed == 4.0 and env.config.max_steps == 30
    assert scenario_path(str(path)) == path


@pytest.mark.parametrize(
    ("text", "key", "reason"),
    [
        ("auv: {cont: 5}\n", "auv.cont", "unknown key"),
        ("auv: {count: five}\n", "auv.count", "integer"),
        ("auv: {count: 40}\n", "auv.count", "1..16"),
        ("max_steps: -3\n", "max_steps", "1..1000000"),
        ("auv: {starts: [[400, 10, 0], [20, 20, 0], [30, 30, 0], [40, 40, 0]]}\n", "auv.starts[0]", "outside"),
        ("static_obstacles: {circles: [[10, 10, 4]]}\n", "static_obstacles.circles[0]", "start of auv_0"),
        ("static_obstacles: {circles: [[150, 141, 3]]}\n", "static_obstacles.circles[0]", "capture point"),
        (
            "moving_obstacles: {obstacles: [{motion: linear, position: [290, 290], speed: 3}]}\n",
            "moving_obstacles.obstacles[0]",
            "start of auv_1",
        ),
        ("moving_obstacles: {obstacles: [{motion: patrol, position: [50, 50]}]}\n", "end", "end point"),
        ("current: {kind: tide}\n", "current.kind", "one of"),
    ],
)
def test_broken_scenario_files_name_file_key_and_reason(tmp_path, text, key, reason):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as info:
        auv_capture_v1.parallel_env(scenario=str(path))
    message = str(info.value)
    assert str(path) in message and key in message and reason in message


@pytest.mark.parametrize(
    ("text", "reason"),
    [("auv: [1, 2\n", "invalid YAML"), ("- 1\n- 2\n", "mapping"), ("!!python/object:os.system 'ls'\n", "invalid YAML")],
)
def test_unparsable_or_unsafe_files_are_refused(tmp_path, text, reason):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=reason):
        load_scenario(str(path))


def test_unknown_scenario_and_missing_file():
    with pytest.raises(ScenarioError, match="unknown scenario"):
        load_scenario("paper_nonexistent")
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario("/no/such/file.yaml")


def test_scenario_and_config_together_are_refused():
    with pytest.raises(ValueError, match="not both"):
        auv_capture_v1.parallel_env(scenario="paper_default", config={"max_steps": 5})


def test_check_layout_accepts_the_shipped_scenarios():
    for name in list_scenarios():
        check_layout(load_scenario(name))


def test_layout_errors_for_keyword_configs_too():
    with pytest.raises(ConfigError, match="covers the start"):
        auv_capture_v1.parallel_env(static_obstacles={"circles": [[290, 10, 5]]})


# ---------------------------------------------------------------- pursuit scenarios (issue 18)
PURSUIT = {
    # name: (motion, speed, evasion)
    "pursuit_constant": ("constant_velocity", 1.0, "weighted"),
    "pursuit_random_walk": ("random_walk", 1.0, "weighted"),
    "pursuit_evasive": ("evasive", 1.5, "weighted"),
    "pursuit_evasive_fast": ("evasive", 2.5, "weighted"),
    "pursuit_evasive_gap": ("evasive", 1.5, "gap"),
    "pursuit_random_evasive": ("evasive", 1.5, "weighted"),
}


def test_pursuit_scenarios_are_shipped_with_their_target_and_header():
    names = list_scenarios()
    for name, (motion, speed, evasion) in PURSUIT.items():
        assert names.get(name), f"{name} missing or without a description"
        cfg = load_scenario(name)
        assert (cfg.target.motion, cfg.target.speed, cfg.target.evasion) == (motion, speed, evasion)
        header = scenario_path(name).read_text(encoding="utf-8").split("\ndescription:")[0]
        assert f"speed {speed}" in header and "Capture rule" in header
    assert (
        load_scenario("pursuit_evasive_fast").target.speed >= 0.5 * load_scenario("pursuit_evasive_fast").auv.max_speed
    )
    # The paper-layout ones share paper_no_current_beside's layout; the random one random_easy's suite.
    beside = load_scenario("paper_no_current_beside")
    for name in PURSUIT:
        cfg = load_scenario(name)
        base = load_scenario("random_easy") if "random_evasive" in name else beside
        assert cfg.static_obstacles == base.static_obstacles and cfg.moving_obstacles == base.moving_obstacles
        assert cfg.auv == base.auv and cfg.capture == base.capture and cfg.max_steps == base.max_steps


@pytest.mark.parametrize("name", list(PURSUIT))
def test_pursuit_scenarios_pass_the_parallel_api_test(name):
    env = auv_capture_v1.parallel_env(scenario=name, max_steps=40)
    parallel_api_test(env, num_cycles=40)


@pytest.mark.parametrize("name", list(PURSUIT))
def test_a_pursuit_target_never_starts_captured_or_unreachable(name):
    from auv_capture_env.core.layout import reachable

    env = auv_capture_v1.parallel_env(scenario=name)
    for seed in range(10):
        env.reset(seed=seed)
        s = env.world_state
        assert not s.capture.occupied.any()
        ok = reachable(
            env.config, s.static_obstacles.x, s.static_obstacles.y, s.static_obstacles.radius,
            s.auvs.x, s.auvs.y, s.capture.x, s.capture.y,
        )  # fmt: skip
        assert ok.all(), f"{name} seed {seed}: a capture point is unreachable"
        # The capture points start clear of every static obstacle and inside the walls.
        gap = np.hypot(
            s.capture.x[0][:, None] - s.static_obstacles.x[0], s.capture.y[0][:, None] - s.static_obstacles.y[0]
        )
        assert (gap > s.static_obstacles.radius[0] + env.config.auv.body_radius).all()
