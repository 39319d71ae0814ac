"""The RLlib ``MultiAgentEnv`` adapter: AUVs scrapped mid-episode and on the last step, spaces, seeding.

No Ray cluster is started here; the tests need the ``ray`` extra installed.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("ray.rllib")

from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.rl.rllib_env import AUVCaptureRLlibEnv, resolve_env_config

pytestmark = pytest.mark.ray

# Two capture points for four AUVs: one collision scraps that AUV and the others go on.
SECTIONS = {"auv": {"count": 4}, "capture": {"num_points": 2}}


def _random_actions(env: object, rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}  # type: ignore[attr-defined]


def _first_scrap(seed: int) -> tuple[int, list[dict[str, np.ndarray]]]:
    """The step at which the first AUV is scrapped with others left, and the random actions up to it."""
    env = auv_capture_v1.parallel_env(**SECTIONS)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = []
    while env.agents:
        actions.append(_random_actions(env, rng))
        _, _, terms, _, _ = env.step(actions[-1])
        if any(terms.values()) and env.agents:
            return len(actions), actions
    raise AssertionError(f"seed {seed}: no AUV was scrapped with others left")


def test_scrapped_auv_leaves_and_the_rest_match_the_parallel_env() -> None:
    seed = 1
    t, _ = _first_scrap(seed)
    env = AUVCaptureRLlibEnv(config_from_dict(None, **SECTIONS))
    par = auv_capture_v1.parallel_env(**SECTIONS)
    obs, _ = env.reset(seed=seed)
    par_obs, _ = par.reset(seed=seed)
    assert env.agents == env.possible_agents == ["auv_0", "auv_1", "auv_2", "auv_3"]
    rng = np.random.default_rng(seed)
    scrapped: set[str] = set()
    steps = 0
    while par.agents:
        actions = _random_actions(par, rng)
        obs, rewards, terms, truncs, _ = env.step(actions)
        par_obs, par_rewards, par_terms, _, _ = par.step(actions)
        steps += 1
        assert set(obs) == set(par_obs) == set(actions)  # every AUV live at the start of the step, no others
        assert not scrapped & set(obs)
        for a in obs:
            np.testing.assert_array_equal(obs[a], par_obs[a])
            assert rewards[a] == par_rewards[a]
            assert terms[a] == par_terms[a]
        assert env.agents == par.agents
        scrapped |= {a for a in actions if terms[a] and par.agents}
        assert terms["__all__"] or truncs["__all__"] or par.agents
        if steps == t:
            assert scrapped and par.agents and not (terms["__all__"] or truncs["__all__"])
    assert terms["__all__"] != truncs["__all__"]  # the episode ended exactly once
    assert env.agents == []


def test_an_auv_scrapped_on_the_last_step_ends_the_episode() -> None:
    seed = 1
    t, actions = _first_scrap(seed)
    config = config_from_dict(None, max_steps=t, **SECTIONS)  # the first scrap now falls on the truncation step
    env = AUVCaptureRLlibEnv(config)
    env.reset(seed=seed)
    for step_actions in actions[:-1]:
        _, _, terms, truncs, _ = env.step(step_actions)
        assert not (terms["__all__"] or truncs["__all__"])
    _, _, terms, truncs, _ = env.step(actions[-1])
    per_agent = {a: (terms[a], truncs[a]) for a in actions[-1]}
    assert (True, False) in per_agent.values() and (False, True) in per_agent.values()  # scrapped and truncated
    assert truncs["__all__"] and not terms["__all__"]
    assert env.agents == []

    # Why the adapter exists: RLlib's PettingZoo wrapper sets neither flag here, though the episode is over.
    wrapper = ParallelPettingZooEnv(auv_capture_v1.parallel_env(config=config))
    wrapper.reset(seed=seed)
    for step_actions in actions:
        _, _, w_terms, w_truncs, _ = wrapper.step(step_actions)
    assert not wrapper.par_env.agents
    assert not w_terms["__all__"] and not w_truncs["__all__"]


def test_spaces_seeding_and_env_config() -> None:
    env = AUVCaptureRLlibEnv({"scenario": "random_easy", "overrides": {"max_steps": 30}})
    assert env.config.max_steps == 30
    assert env.config == resolve_env_config({"scenario": "random_easy", "overrides": {"max_steps": 30}})
    first, _ = env.reset(seed=3)
    for a in env.possible_agents:
        assert env.get_observation_space(a).contains(first[a])
        assert env.get_action_space(a) == env.env.action_space(a)
    again, _ = env.reset(seed=3)
    for a in first:
        np.testing.assert_array_equal(first[a], again[a])
    with pytest.raises(ValueError, match="env_config keys"):
        AUVCaptureRLlibEnv({"scenario": "random_easy", "max_steps": 30})


def test_rllib_env_checker_passes() -> None:
    from ray.rllib.utils.pre_checks.env import check_multiagent_environments

    check_multiagent_environments(AUVCaptureRLlibEnv({"overrides": SECTIONS}))


def test_importing_the_package_imports_neither_ray_nor_torch() -> None:
    code = (
        "import sys, auv_capture_env\n"
        "from auv_capture_env.policies.base import is_policy_name\n"
        "assert is_policy_name('rllib:some/dir')\n"
        "bad = [m for m in ('ray', 'torch') if m in sys.modules]\n"
        "sys.exit(f'imported {bad}' if bad else 0)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_compare_backend_usage_errors(capsys: pytest.CaptureFixture) -> None:
    from auv_capture_env.cli import main as cli_main

    assert cli_main(["compare", "--policies", "greedy", "--seeds", "1", "--address", "auto"]) == 2
    assert "--address is for --backend ray" in capsys.readouterr().err
    assert cli_main(["compare", "--policies", "greedy", "--seeds", "1", "--backend", "ray", "--workers", "2"]) == 2
    assert "--workers is for --backend local" in capsys.readouterr().err
