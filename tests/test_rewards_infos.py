"""Reward parts, their weighting, and what infos carry at collisions, success and truncation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import OPEN_WATER, make_env, merge, random_policy

from auv_capture_env import make_policy
from auv_capture_env.env.infos import COLLISION_KINDS, INFO_KEYS, REWARD_PARTS

PARTS = {"progress", "occupy", "success", "collision", "energy", "time"}
WEIGHTS = {"progress": 2.0, "occupy": 0.5, "success": 3.0, "collision": 7.0, "energy": 0.2, "time": 0.3}
STOP = np.array([-1.0, 0.0], np.float32)
AHEAD = np.array([1.0, 0.0], np.float32)


def _weighted(parts: dict, weights: dict) -> float:
    return sum(weights[k] * parts[k] for k in PARTS)


def parts_of(info: dict) -> dict:
    return dict(zip(REWARD_PARTS, info["reward_parts"].tolist(), strict=True))


def kind_of(info: dict) -> str:
    return COLLISION_KINDS[info["collision_kind"]]


def check_layout(info: dict) -> None:
    # The same keys and types at every call: what TorchRL builds its info spec from.
    assert tuple(info) == INFO_KEYS
    assert info["reward_parts"].shape == (len(REWARD_PARTS),) and info["reward_parts"].dtype == np.float64
    assert type(info["collided"]) is bool and type(info["occupied"]) is bool
    assert type(info["collision_kind"]) is int and type(info["assigned_point"]) is int
    assert type(info["distance_to_point"]) is float


def _greedy(env):
    policy = make_policy("greedy")
    policy.reset(env.config, np.random.default_rng(0))
    index = {a: i for i, a in enumerate(env.possible_agents)}

    def act(env, observations):
        actions = policy.act(env.team_view())[0]
        return {a: actions[index[a]] for a in env.agents}

    return act


@pytest.mark.parametrize(
    ("cfg", "policy", "nonzero"),
    [
        ({}, "random", {"progress", "collision", "energy", "time"}),
        ({"action_mode": "discrete", "auv": {"count": 6}}, "random", {"progress", "collision", "energy", "time"}),
        (
            {"action_mode": "velocity", "current": {"kind": "vortex"}, "capture": {"reassign_every_step": True}},
            "random",
            {"progress", "energy", "time"},
        ),
        (OPEN_WATER, "greedy", PARTS - {"collision"}),
    ],
)
def test_reward_is_the_weighted_sum_of_its_parts(cfg, policy, nonzero):
    env = make_env(cfg, {"rewards": WEIGHTS, "max_steps": 40 if policy == "random" else 200})
    act = random_policy(np.random.default_rng(4)) if policy == "random" else _greedy(env)
    env.reset(seed=2)
    vmax = env.config.auv.max_speed
    seen = set()

    def snapshot():
        cap = env.world_state.capture
        return (
            {a: float(cap.distance[0, i]) for i, a in enumerate(env.possible_agents)},
            {a: int(cap.assignment[0, i]) for i, a in enumerate(env.possible_agents)},
        )

    prev_distance, prev_point = snapshot()
    for _ in range(120):
        if not env.agents:
            env.reset()
            prev_distance, prev_point = snapshot()
        _, rewards, _, _, infos = env.step(act(env, {}))
        s = env.world_state
        for agent, info in infos.items():
            i = env.possible_agents.index(agent)
            check_layout(info)
            parts = parts_of(info)
            assert set(parts) == PARTS
            assert all(isinstance(v, float) for v in parts.values())
            assert rewards[agent] == pytest.approx(_weighted(parts, WEIGHTS), rel=1e-12, abs=1e-12)
            seen |= {k for k, v in parts.items() if v != 0.0}
            # What each part means.
            assert parts["time"] == -1.0
            assert parts["energy"] == pytest.approx(-((s.auvs.speed[0, i] / vmax) ** 3), abs=1e-12)
            assert parts["occupy"] == float(info["occupied"])
            assert parts["collision"] == (-1.0 if info["collided"] else 0.0)
            assert parts["success"] in (0.0, 1.0)
            assert (kind_of(info) != "none") == info["collided"]
            if info["assigned_point"] == prev_point[agent] and prev_point[agent] >= 0:
                expected = (prev_distance[agent] - info["distance_to_point"]) / vmax
                assert parts["progress"] == pytest.approx(expected, rel=1e-9, abs=1e-12)
                assert abs(parts["progress"]) <= 1.0 + 8.0 / vmax  # speed plus current per step
            else:
                assert parts["progress"] == 0.0
            prev_distance[agent] = info["distance_to_point"]
            prev_point[agent] = info["assigned_point"]
    # Every weight was exercised by a nonzero part.
    assert nonzero <= seen


def test_default_weights_are_the_documented_ones():
    env = make_env({})
    w = env.config.rewards
    assert (w.progress, w.occupy, w.success, w.collision, w.energy, w.time) == (1.0, 0.1, 10.0, 10.0, 0.01, 0.01)


def _doomed(num_points: int, extra=None):
    # auv_0 starts 1.5 from the surface of a static obstacle, facing it.
    return make_env(
        OPEN_WATER,
        {
            "auv": {
                "count": 4,
                "starts": [[100.0, 100.0, 0.0], [20.0, 280.0, 0.0], [280.0, 20.0, math.pi], [280.0, 280.0, math.pi]],
            },
            "capture": {"num_points": num_points},
            "static_obstacles": {"circles": [[103.0, 100.0, 1.0]]},
            "rewards": WEIGHTS,
            "max_steps": 50,
        },
        extra or {},
    )


def test_a_collision_terminates_only_that_agent():
    env = _doomed(num_points=2)
    env.reset(seed=0)
    actions = {a: STOP for a in env.agents}
    actions["auv_0"] = AHEAD
    _, rewards, term, trunc, infos = env.step(actions)
    assert term == {"auv_0": True, "auv_1": False, "auv_2": False, "auv_3": False}
    assert trunc == {a: False for a in term}
    assert env.agents == ["auv_1", "auv_2", "auv_3"]
    i0 = infos["auv_0"]
    assert i0["collided"] is True and kind_of(i0) == "static_obstacle"
    assert parts_of(i0)["collision"] == -1.0
    assert rewards["auv_0"] == pytest.approx(_weighted(parts_of(i0), WEIGHTS))
    assert rewards["auv_0"] <= -WEIGHTS["collision"]
    assert i0["assigned_point"] == -1
    assert set(env.agent_metrics) == {"auv_0"}
    m = env.agent_metrics["auv_0"]
    assert m["collided"] is True and m["collision_kind"] == "static_obstacle"
    assert m["path_length"] == pytest.approx(1.5)  # from 100 to the contact at 103 - 1 - 0.5
    assert env.episode_metrics is None  # the episode goes on
    for a in ("auv_1", "auv_2", "auv_3"):
        assert infos[a]["collided"] is False and kind_of(infos[a]) == "none"
        assert parts_of(infos[a])["collision"] == 0.0
        check_layout(infos[a])
    # The others continue, and the wreck stays where it hit.
    wreck = (env.world_state.auvs.x[0, 0], env.world_state.auvs.y[0, 0])
    obs, rewards, term, trunc, infos = env.step({a: STOP for a in env.agents})
    assert set(obs) == {"auv_1", "auv_2", "auv_3"} and set(rewards) == set(obs) == set(infos)
    assert (env.world_state.auvs.x[0, 0], env.world_state.auvs.y[0, 0]) == wreck
    # Teammates see the wreck as not alive.
    spec = env.observation_spec
    mates = obs["auv_1"][spec["teammates"]].reshape(-1, 3)
    assert mates[0, 2] == 0.0 and mates[1, 2] == 1.0 and mates[2, 2] == 1.0


def test_a_scrapped_assigned_auv_hands_its_point_to_a_spare():
    env = _doomed(num_points=2)
    _, infos = env.reset(seed=0)
    points = {a: info["assigned_point"] for a, info in infos.items()}
    assert points["auv_0"] >= 0  # auv_0, near the centre, holds a point
    spares = [a for a, p in points.items() if p == -1]
    assert len(spares) == 2
    actions = {a: STOP for a in env.agents}
    actions["auv_0"] = AHEAD
    _, _, _, _, infos = env.step(actions)
    new_points = {a: infos[a]["assigned_point"] for a in ("auv_1", "auv_2", "auv_3")}
    assert sorted(p for p in new_points.values() if p >= 0) == [0, 1]
    took_over = [a for a in spares if new_points[a] >= 0]
    assert len(took_over) == 1
    # Its point changed in this step, so it earns no progress for it.
    assert parts_of(infos[took_over[0]])["progress"] == 0.0


def test_fewer_live_auvs_than_points_ends_the_episode_for_everyone():
    env = _doomed(num_points=4)
    env.reset(seed=0)
    actions = {a: STOP for a in env.agents}
    actions["auv_0"] = AHEAD
    _, _, term, trunc, infos = env.step(actions)
    assert all(term.values()) and not any(trunc.values())
    assert env.agents == []
    assert set(env.agent_metrics) == set(infos) == set(env.possible_agents)
    em = env.episode_metrics
    assert em["success"] is False and em["collisions"] == 1 and em["auvs_lost"] == 1
    assert em["collisions_by_kind"]["static_obstacle"] == 1
    assert env.agent_metrics["auv_1"]["collided"] is False


@pytest.mark.parametrize("mode", ["speed_turn", "discrete"])
def test_success_terminates_every_remaining_agent_with_episode_metrics(mode):
    env = make_env(OPEN_WATER, {"action_mode": mode, "rewards": WEIGHTS, "max_steps": 200})
    policy = make_policy("greedy")
    env.reset(seed=0)
    policy.reset(env.config, np.random.default_rng(0))
    index = {a: i for i, a in enumerate(env.possible_agents)}
    last = None
    steps = 0
    while env.agents:
        actions = policy.act(env.team_view())[0]
        live = list(env.agents)
        out = env.step({a: actions[index[a]] for a in live})
        steps += 1
        _, rewards, term, trunc, infos = out
        if env.agents:
            assert not any(term.values()) and not any(trunc.values())
            assert all(parts_of(p)["success"] == 0.0 for p in infos.values())
            assert env.episode_metrics is None
        last = (live, out)
    live, (_, rewards, term, trunc, infos) = last
    assert set(term) == set(live)
    assert all(term.values()) and not any(trunc.values())
    for a in live:
        info = infos[a]
        assert parts_of(info)["success"] == 1.0
        assert info["occupied"] is True and parts_of(info)["occupy"] == 1.0
        assert env.agent_metrics[a]["occupied"] is True
        assert rewards[a] == pytest.approx(_weighted(parts_of(info), WEIGHTS))
        assert rewards[a] >= WEIGHTS["success"] - 1.0
    em = env.episode_metrics
    assert em["success"] is True and em["capture_time"] == steps == em["steps"]
    assert em["collisions"] == 0
    # reset clears the metrics of the last episode.
    env.reset(seed=1)
    assert env.episode_metrics is None and env.agent_metrics == {}


def test_truncation_at_max_steps_for_every_live_agent():
    env = make_env(OPEN_WATER, {"max_steps": 5})
    obs, _ = env.reset(seed=0)
    spec = env.observation_spec
    for t in range(1, 6):
        obs, _, term, trunc, infos = env.step({a: STOP for a in env.agents})
        assert not any(term.values())
        assert all(trunc.values()) == (t == 5)
        assert any(trunc.values()) == (t == 5)
        # The observation's "time left" runs down to 0.
        assert obs["auv_0"][spec["status"]][3] == pytest.approx(1 - t / 5)
    assert set(trunc) == {"auv_0", "auv_1", "auv_2", "auv_3"}
    assert env.agents == []
    for a in infos:
        assert env.agent_metrics[a]["collided"] is False
    em = env.episode_metrics
    assert em["steps"] == 5 and em["success"] is False and em["capture_time"] is None
    assert int(env.world_state.t[0]) == 5


def test_truncation_after_a_collision_covers_only_live_agents():
    env = _doomed(num_points=2, extra={"max_steps": 3})
    env.reset(seed=0)
    actions = {a: STOP for a in env.agents}
    actions["auv_0"] = AHEAD
    env.step(actions)
    env.step({a: STOP for a in env.agents})
    _, _, term, trunc, _ = env.step({a: STOP for a in env.agents})
    assert set(trunc) == {"auv_1", "auv_2", "auv_3"}
    assert all(trunc.values()) and not any(term.values())
    assert env.episode_metrics["collisions"] == 1
    assert env.episode_metrics["steps"] == 3


def test_agents_collide_with_each_other_as_auv_collisions():
    env = make_env(
        OPEN_WATER,
        {
            "auv": {"count": 2, "starts": [[100.0, 150.0, 0.0], [104.0, 150.0, math.pi]]},
            "capture": {"num_points": 1},
        },
    )
    env.reset(seed=0)
    _, _, term, _, infos = env.step({a: AHEAD for a in env.agents})
    assert term == {"auv_0": True, "auv_1": True}
    assert kind_of(infos["auv_0"]) == "auv" and kind_of(infos["auv_1"]) == "auv"
    a = env.world_state.auvs
    # 4 apart, closing at 10 per step: both stop where the bodies touch.
    assert a.x[0, 1] - a.x[0, 0] == pytest.approx(2 * env.config.auv.body_radius)
    assert env.episode_metrics["collisions_by_kind"]["auv"] == 2


def test_reset_infos_carry_the_assigned_point():
    env = make_env(merge(OPEN_WATER, {"auv": {"count": 6}}))
    _, infos = env.reset(seed=0)
    for info in infos.values():
        check_layout(info)
        assert not info["reward_parts"].any() and not info["collided"] and info["collision_kind"] == 0
    points = [infos[a]["assigned_point"] for a in env.possible_agents]
    assert sorted(p for p in points if p >= 0) == [0, 1, 2, 3]
    assert points.count(-1) == 2
