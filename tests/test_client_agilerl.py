"""AgileRL trains on ``auv_capture_v1`` unmodified (issue 15's client matrix).

AgileRL pins ``tensordict==0.13.0`` and ``pettingzoo<1.27`` while TorchRL 0.11
needs ``tensordict<0.12``, so it lives in a venv of its own (``.ci/run``; docs/training.md, "Other RL libraries");
in the project's main venv these tests are skipped. Tested with agilerl 2.58.0
(which imports ``peft`` without declaring it: install ``peft==0.21.0`` too).

* MADDPG, 6 AUVs for 4 points, through AgileRL's usual
  ``make_multi_agent_vect_envs`` (2 worlds in subprocesses): collided AUVs
  leave while the others go on; AgileRL sends NaN actions for them, which its
  vector env drops, and MADDPG masks their NaN rewards and dones.
* IPPO with as many AUVs as points (no AUV leaves while others go on).
* IPPO with agents that leave: AgileRL 2.58's ``IPPO.learn`` feeds the NaN
  rewards and dones of departed agents into its GAE unmasked
  (``agilerl/algorithms/ippo.py``, ``_learn_individual``), so the weights turn
  NaN after the first update, its actions turn NaN, and its vector env then
  sends no action for live AUVs (the env's ``InvalidActionError``). A strict
  xfail: it starts failing when AgileRL fixes this.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("agilerl")

from agilerl.algorithms import IPPO, MADDPG  # noqa: E402
from agilerl.components.replay_buffer import ReplayBuffer  # noqa: E402
from agilerl.training.train_multi_agent_off_policy import train_multi_agent_off_policy  # noqa: E402
from agilerl.training.train_multi_agent_on_policy import train_multi_agent_on_policy  # noqa: E402
from agilerl.utils.utils import make_multi_agent_vect_envs  # noqa: E402
from agilerl.vector.dummy_vec_env import PzDummyVecEnv  # noqa: E402

from auv_capture_env import auv_capture_v1  # noqa: E402
from auv_capture_env.env.actions import InvalidActionError  # noqa: E402

pytestmark = [pytest.mark.agilerl, pytest.mark.filterwarnings("ignore::DeprecationWarning")]

NET = {"encoder_config": {"hidden_size": [32]}, "head_config": {"hidden_size": [32]}}


def spaces_of(**kwargs: Any) -> tuple[list[str], list[Any], list[Any]]:
    env = auv_capture_v1.parallel_env(**kwargs)
    ids = list(env.possible_agents)
    return ids, [env.observation_space(a) for a in ids], [env.action_space(a) for a in ids]


def finite_weights(agent: Any) -> bool:
    return all(bool(torch.isfinite(p).all()) for p in agent.actors.parameters())


def test_maddpg_six_auvs_async_vector_env(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # AgileRL writes nothing without checkpoints; keep it out of the repo anyway
    torch.manual_seed(0)
    kwargs = {"auv": {"count": 6}, "max_steps": 60}
    env = make_multi_agent_vect_envs(auv_capture_v1.parallel_env, num_envs=2, **kwargs)
    try:
        env.reset(seed=0)
        ids, obs_spaces, act_spaces = spaces_of(**kwargs)
        agent = MADDPG(
            observation_spaces=obs_spaces,
            action_spaces=act_spaces,
            agent_ids=ids,
            batch_size=32,
            learn_step=16,
            vect_noise_dim=2,
            net_config=NET,
            device="cpu",
        )
        pop, fitnesses = train_multi_agent_off_policy(
            env,
            "auv_capture_v1",
            "MADDPG",
            [agent],
            memory=ReplayBuffer(2000),
            max_steps=120,
            evo_steps=60,
            eval_steps=30,
            learning_delay=32,
            verbose=False,
        )
    finally:
        env.close()
    assert pop[0].steps >= 120
    assert len(fitnesses) == 1 and np.isfinite(fitnesses[0])
    assert finite_weights(pop[0])


def _ippo_run(count: int) -> tuple[Any, list[float]]:
    torch.manual_seed(0)
    kwargs = {"auv": {"count": count}, "max_steps": 60}
    env = PzDummyVecEnv(auv_capture_v1.parallel_env(**kwargs))
    env.reset(seed=0)
    ids, obs_spaces, act_spaces = spaces_of(**kwargs)
    agent = IPPO(
        observation_spaces=obs_spaces,
        action_spaces=act_spaces,
        agent_ids=ids,
        learn_step=64,
        batch_size=64,
        update_epochs=1,
        net_config=NET,
        device="cpu",
    )
    pop, fitnesses = train_multi_agent_on_policy(
        env, "auv_capture_v1", "IPPO", [agent], max_steps=128, evo_steps=128, eval_steps=30, verbose=False
    )
    return pop[0], fitnesses


def test_ippo_as_many_auvs_as_points(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    agent, fitnesses = _ippo_run(4)
    assert agent.steps >= 128
    assert np.isfinite(fitnesses[0])
    assert finite_weights(agent)


@pytest.mark.xfail(
    strict=True,
    raises=(AssertionError, InvalidActionError),
    reason="AgileRL 2.58 IPPO.learn puts departed agents' NaN rewards/dones into GAE unmasked: NaN weights",
)
def test_ippo_six_auvs_agents_leave(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    agent, _ = _ippo_run(6)
    assert finite_weights(agent)
