"""Scenario families: per-episode draws within the ranges, reproducible per seed, solvable, validated."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.params import ConfigError
from auv_capture_env.policies.pretrained import config_fields
from auv_capture_env.scenarios import ScenarioError
from auv_capture_env.scenarios.families import draw_config, episode_config, list_families, load_family


@pytest.mark.parametrize("name", sorted(list_families()))
def test_members_stay_in_the_ranges_keep_the_layout_and_reset(name):
    family = load_family(name)
    p = family.params
    seen_kinds, seen_counts = set(), set()
    for seed in range(12):
        config = episode_config(family, seed)
        assert config_fields(config) == config_fields(family.config)  # one policy reads every member
        if p.current_kinds is not None:
            seen_kinds.add(config.current.kind)
            assert config.current.kind in p.current_kinds
        if p.current_magnitude is not None and config.current.kind == "uniform":
            assert p.current_magnitude[0] <= config.current.magnitude <= p.current_magnitude[1]
        if p.static_count is not None:
            assert p.static_count[0] <= config.static_obstacles.count <= p.static_count[1]
            seen_counts.add(config.static_obstacles.count)
        if p.moving_count is not None:
            assert p.moving_count[0] <= config.moving_obstacles.count <= p.moving_count[1]
        if p.max_speed is not None:
            assert p.max_speed[0] <= config.auv.max_speed <= p.max_speed[1]
        if p.start_jitter is not None:
            assert p.start_jitter[0] <= config.auv.start_jitter <= p.start_jitter[1]
        env = auv_capture_v1.parallel_env(config=config)
        env.reset(seed=seed)  # raises if the drawn layout cannot be laid out solvably
        env.close()
    assert p.current_kinds is None or len(p.current_kinds) == 1 or len(seen_kinds) > 1
    assert p.static_count is None or len(seen_counts) > 1


def test_episode_configs_are_fixed_by_the_seed():
    family = load_family("easy_family")
    assert episode_config(family, 7) == episode_config(family, 7)
    assert len({episode_config(family, s) for s in range(8)}) == 8
    # A run's own generator draws other members than the test seeds' streams.
    assert draw_config(family, np.random.default_rng(7)) != episode_config(family, 7)


def test_perimeter_starts_head_for_the_centre():
    family = load_family("easy_family")
    starts = [c.auv.starts for c in (episode_config(family, s) for s in range(20)) if c.auv.starts is not None]
    assert 0 < len(starts) < 20  # perimeter_starts 0.5
    w, h = family.config.workspace.width, family.config.workspace.height
    for x, y, heading in starts[0]:
        assert min(x, w - x, y, h - y) < 11  # on the inset border
        assert math.isclose(heading, math.atan2(h / 2 - y, w / 2 - x))


def test_bad_family_files_name_the_key(tmp_path):
    def write(text: str):
        path = tmp_path / "f.yaml"
        path.write_text(text, encoding="utf-8")
        return path

    with pytest.raises(ScenarioError, match=r"family\.current_magnitude: needs low <= high"):
        load_family(write("base: random_easy\nfamily: {current_magnitude: [3, 1]}\n"))
    with pytest.raises(ScenarioError, match=r"family\.static_cont: unknown key"):
        load_family(write("base: random_easy\nfamily: {static_cont: [3, 5]}\n"))
    with pytest.raises(ScenarioError, match=r"family\.current_kinds: kinds are none or uniform"):
        load_family(write("base: random_easy\nfamily: {current_kinds: [vortex]}\n"))
    with pytest.raises(ScenarioError, match=r"family\.static_count: the base scenario places"):
        load_family(write("base: paper_static_current\nfamily: {static_count: [3, 5]}\n"))
    with pytest.raises(ScenarioError, match="base: required"):
        load_family(write("family: {}\n"))
    with pytest.raises(ScenarioError, match="bases: unknown key"):
        load_family(write("bases: random_easy\n"))
    with pytest.raises(ScenarioError, match="unknown family"):
        load_family("no_such_family")
    with pytest.raises(ConfigError, match=r"perimeter_starts: must be in \[0, 1\]"):
        load_family(write("base: random_easy\nfamily: {perimeter_starts: 2}\n"))


def test_family_vec_env_redraws_a_world_when_its_episode_ends():
    pytest.importorskip("stable_baselines3")
    from auv_capture_env.rl.family_vec_env import FamilyVecEnv
    from auv_capture_env.scenarios.families import with_overrides

    short = [with_overrides(load_family(n), {"max_steps": 6}) for n in ("easy_family", "medium_family")]
    env = FamilyVecEnv(short, num_worlds=3)
    assert env.num_envs == 3 * env.num_agents
    env.seed(4)
    obs = env.reset()
    assert obs.shape == (env.num_envs, env.observation_space.shape[0])
    first = list(env.members)
    assert len(set(first)) == 3  # each world plays its own member
    rng = np.random.default_rng(0)
    ended = np.zeros(env.num_envs, dtype=bool)
    for _ in range(7):  # every episode is truncated at 6 steps
        env.step_async(rng.uniform(-1, 1, (env.num_envs, 2)).astype(np.float32))
        obs, rewards, dones, infos = env.step_wait()
        ended |= dones
        assert np.all(np.isfinite(obs)) and rewards.shape == (env.num_envs,)
        assert all(info.get("world", 0) < 3 for info in infos)
    assert ended.all() and all(a != b for a, b in zip(first, env.members, strict=True))
    env.seed(4)
    env.reset()
    assert env.members == first  # the same seed draws the same members
    env.close()
    with pytest.raises(ValueError, match="layouts or action spaces differ"):
        FamilyVecEnv([short[0], with_overrides(short[1], {"sensors": {"num_beams": 5}})])


def test_train_sb3_refuses_a_family_it_cannot_train_on():
    pytest.importorskip("stable_baselines3")
    baselines = str(Path(__file__).resolve().parents[1] / "baselines")
    if baselines not in sys.path:
        sys.path.insert(0, baselines)
    import train_sb3

    with pytest.raises(SystemExit):
        train_sb3.parse_args(["--family", "no_such_family"])
    with pytest.raises(SystemExit):
        train_sb3.parse_args(["--family", "easy_family", "--central-critic"])
    args = train_sb3.parse_args(["--family", "easy_family,medium_family", "--set", "max_steps=20"])
    assert [f.name for f in train_sb3.family_list(args.family, args.set)] == ["easy_family", "medium_family"]
    assert train_sb3.resolve_config(args).max_steps == 20
