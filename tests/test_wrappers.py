"""The VVS wrapper around planners that expose a desired ground velocity."""

from __future__ import annotations

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1
from auv_capture_env.policies import make_policy
from auv_capture_env.policies.simple import GreedyPolicy, RandomPolicy
from auv_capture_env.policies.wrappers import VVSWrapper
from auv_capture_env.rollout import run_episode


def _open_water(current_angle: float) -> dict:
    return {
        "auv": {"count": 1, "starts": [[20, 150, 0.0]]},
        "capture": {"num_points": 1, "angle_offset": np.pi},
        "static_obstacles": {"circles": []},
        "moving_obstacles": {"obstacles": []},
        "current": {"kind": "uniform", "magnitude": 2.0, "angle": current_angle},
    }


def test_vvs_wrapper_holds_the_straight_line_in_a_cross_current():
    # Straight east to (140, 150) under a current from the south: with VVS the track stays on y = 150.
    env = auv_capture_v1.parallel_env(**_open_water(np.pi / 2))
    env.reset(seed=0)
    policy = VVSWrapper(GreedyPolicy(compensate_current=False))
    policy.reset(env.config, np.random.default_rng(0))
    assert policy.name == "greedy+vvs"
    for _ in range(8):
        actions = policy.act(env.team_view())[0]
        env.step({"auv_0": actions[0]})
    # Only the first steps, while the AUV turns into its crab angle, leave the line.
    assert abs(float(env.world_state.auvs.y[0, 0]) - 150.0) < 3.0
    env.reset(seed=0)
    plain = GreedyPolicy(compensate_current=False)
    plain.reset(env.config, np.random.default_rng(0))
    for _ in range(8):
        env.step({"auv_0": plain.act(env.team_view())[0, 0]})
    assert float(env.world_state.auvs.y[0, 0]) - 150.0 > 10.0  # drifted north with the current


def test_vvs_variants_are_registered_and_forward_the_planner():
    policy = make_policy("astar+vvs")
    assert isinstance(policy, VVSWrapper) and policy.name == "astar+vvs"
    env = auv_capture_v1.parallel_env(scenario="paper_comparison")
    m = run_episode(env, policy, seed=0)
    assert m["success"]
    assert m["cross_track_mean_per_auv"][0] is not None  # planned_paths() reached through the wrapper


def test_vvs_wrapper_needs_a_ground_velocity_plan():
    with pytest.raises(TypeError, match="desired_ground_velocity"):
        VVSWrapper(RandomPolicy())
