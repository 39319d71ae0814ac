"""Single-agent Gymnasium views of the env, registered as ``AUVCapture-v0`` and ``AUVCaptureSingle-v0``.

Both wrap one :class:`~auv_capture_env.env.parallel_env.AUVCaptureEnv` and
take its arguments (``config=``, ``scenario=``, keyword sections,
``render_mode=``). ``reset(seed=s)`` seeds the wrapped env with ``s``, so the
worlds are those of :func:`~auv_capture_env.rollout.run_episode` with the
same seed. Only the vector observation is supported (``grid.enabled`` is
refused). Neither module imports torch::

    import gymnasium
    import auv_capture_env  # registers the ids

    env = gymnasium.make("AUVCapture-v0", scenario="paper_no_current")
    env = gymnasium.make("AUVCaptureSingle-v0", others="apf", agent=0)
    envs = gymnasium.make_vec("AUVCapture-v0", num_envs=64, vectorization_mode="vector_entry_point")

``make_vec`` with ``vectorization_mode="vector_entry_point"`` steps the
worlds together in the batched env
(:func:`~auv_capture_env.vector.gym.make_gymnasium_vector`; Gymnasium's
default ``autoreset_mode="next_step"``, which its vector wrappers need, or
``"same_step"``);
``"sync"`` and ``"async"`` vectorize the single env as usual.

``AUVCapture-v0`` (:class:`CentralizedAUVCaptureEnv`): one agent controls all
``N`` AUVs. The observation is the ``N`` agent vectors end to end
(``N * D``, agent order; a scrapped AUV's part stays as it was when it was
scrapped), the action the ``N`` actions end to end (``Box(-1, 1, (2 N,))``,
or ``MultiDiscrete([15] * N)`` with ``action_mode="discrete"``; a scrapped
AUV's part is ignored), the reward the sum of the AUVs' rewards of the step.
The episode terminates when the PettingZoo episode ends by success or
failure and is truncated at ``max_steps``.

``AUVCaptureSingle-v0`` (:class:`SingleAUVCaptureEnv`): AUV ``agent`` (index,
default 0) learns; the others are driven by the scripted policy registered
as ``others`` (default ``greedy``; any name :func:`~auv_capture_env.make_policy`
knows), seeded like :func:`~auv_capture_env.rollout.run_episode` does
(``default_rng([seed, 1])``). Observation, action and reward are the
learning AUV's own; its episode terminates when it is scrapped or the
mission ends, and is truncated at ``max_steps``.

Infos of both: ``alive`` (bool per AUV) every step and, when the PettingZoo
episode ends, ``episode_metrics`` (see :func:`auv_capture_env.metrics.episode_metrics`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.policies.base import make_policy, policy_rng

__all__ = ["CENTRALIZED_ID", "SINGLE_ID", "CentralizedAUVCaptureEnv", "SingleAUVCaptureEnv", "register_envs"]

CENTRALIZED_ID = "AUVCapture-v0"
SINGLE_ID = "AUVCaptureSingle-v0"


def _make_parallel(
    render_mode: str | None, config: EnvConfig | Mapping[str, Any] | None, scenario: str | None, sections: Any
) -> AUVCaptureEnv:
    env = AUVCaptureEnv(render_mode=render_mode, config=config, scenario=scenario, **sections)
    if env.config.grid.enabled:
        raise ValueError("the Gymnasium views support the vector observation only; leave grid.enabled off")
    return env


class _ParallelView(gym.Env):
    """Shared parts of the two views: the wrapped parallel env, rendering and closing."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 10}  # noqa: RUF012 - Gymnasium's convention

    def __init__(
        self,
        render_mode: str | None,
        config: EnvConfig | Mapping[str, Any] | None,
        scenario: str | None,
        sections: dict[str, Any],
    ) -> None:
        self.parallel_env = _make_parallel(render_mode, config, scenario, sections)
        self.render_mode = render_mode
        self.config: EnvConfig = self.parallel_env.config
        self.agents = list(self.parallel_env.possible_agents)
        n, d = len(self.agents), self.parallel_env.observation_spec.size
        # Latest observation of every AUV, kept for scrapped ones (frozen).
        self._obs = np.zeros((n, d), dtype=np.float32)

    def _store(self, observations: Mapping[str, Any]) -> None:
        for i, agent in enumerate(self.agents):  # at the API edge
            if agent in observations:
                self._obs[i] = observations[agent]

    def _alive(self) -> np.ndarray:
        return self.parallel_env.world_state.auvs.alive[0].copy()

    def render(self) -> np.ndarray | None:  # type: ignore[override]  # Gymnasium's RenderFrame is a TypeVar
        """The wrapped env's frame (``rgb_array``), or ``None``."""
        return self.parallel_env.render()

    def close(self) -> None:
        """Close the wrapped env."""
        self.parallel_env.close()


class CentralizedAUVCaptureEnv(_ParallelView):
    """One agent controlling every AUV, flat observations and actions (``AUVCapture-v0``).

    Args:
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        scenario: A shipped scenario name or a YAML path (not with ``config``).
        **sections: Config sections merged on top, as in ``parallel_env``.
    """

    def __init__(
        self,
        render_mode: str | None = None,
        config: EnvConfig | Mapping[str, Any] | None = None,
        scenario: str | None = None,
        **sections: Any,
    ) -> None:
        super().__init__(render_mode, config, scenario, sections)
        n = len(self.agents)
        spec = self.parallel_env.observation_spec
        self.observation_space = spaces.Box(np.tile(spec.low, n), np.tile(spec.high, n), dtype=np.float32)
        single = self.parallel_env.action_space(self.agents[0])
        if isinstance(single, spaces.Discrete):
            self.action_space: spaces.Space = spaces.MultiDiscrete([int(single.n)] * n)
        else:
            self.action_space = spaces.Box(-1.0, 1.0, shape=(2 * n,), dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; ``seed`` seeds the wrapped env (``None`` continues its generator).

        Returns:
            The flat observation and ``{"alive": ...}``.
        """
        super().reset(seed=seed)
        observations, _ = self.parallel_env.reset(seed=seed, options=options)
        self._store(observations)
        return self._obs.reshape(-1).copy(), {"alive": self._alive()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply every AUV's part of ``action`` (scrapped AUVs' parts are ignored).

        Returns:
            ``(observation, reward, terminated, truncated, info)``; the reward
            is the sum over the AUVs that were live at the start of the step.
        """
        n = len(self.agents)
        per_agent: np.ndarray
        if isinstance(self.action_space, spaces.MultiDiscrete):
            per_agent = np.asarray(action).reshape(n)
        else:
            per_agent = np.asarray(action, dtype=np.float32).reshape(n, 2)
        live = self.parallel_env.agents
        index = {a: i for i, a in enumerate(self.agents)}
        observations, rewards, _, truncs, _ = self.parallel_env.step({a: per_agent[index[a]] for a in live})
        self._store(observations)
        reward = float(sum(rewards.values()))
        info: dict[str, Any] = {"alive": self._alive()}
        ended = not self.parallel_env.agents
        truncated = ended and any(truncs.values())
        if ended:
            info["episode_metrics"] = self.parallel_env.episode_metrics
        return self._obs.reshape(-1).copy(), reward, ended and not truncated, truncated, info


class SingleAUVCaptureEnv(_ParallelView):
    """One learning AUV among teammates driven by a scripted policy (``AUVCaptureSingle-v0``).

    Args:
        render_mode: ``None``, ``"rgb_array"`` or ``"human"``.
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        scenario: A shipped scenario name or a YAML path (not with ``config``).
        agent: Index of the learning AUV.
        others: Registered name of the teammates' policy (``greedy``, ``apf``, ``bnwn``, ...).
        **sections: Config sections merged on top, as in ``parallel_env``.
    """

    def __init__(
        self,
        render_mode: str | None = None,
        config: EnvConfig | Mapping[str, Any] | None = None,
        scenario: str | None = None,
        agent: int = 0,
        others: str = "greedy",
        **sections: Any,
    ) -> None:
        super().__init__(render_mode, config, scenario, sections)
        if not 0 <= agent < len(self.agents):
            raise ValueError(f"agent must be an AUV index in 0..{len(self.agents) - 1}, got {agent}")
        self.agent_index = agent
        self.agent = self.agents[agent]
        self.others = make_policy(others)
        self.observation_space = self.parallel_env.observation_space(self.agent)
        self.action_space = self.parallel_env.action_space(self.agent)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start an episode; the teammates' policy gets ``default_rng([seed, 1])``.

        Returns:
            The learning AUV's observation and ``{"alive": ...}``.
        """
        super().reset(seed=seed)
        observations, _ = self.parallel_env.reset(seed=seed, options=options)
        policy_seed = seed if seed is not None else int(self.np_random.integers(2**62))
        self.others.reset(self.config, policy_rng(policy_seed))
        self._observe_others(observations)
        self._store(observations)
        return self._obs[self.agent_index].copy(), {"alive": self._alive()}

    def _observe_others(self, observations: Mapping[str, Any]) -> None:
        observe = getattr(self.others, "observe", None)
        if observe is not None:
            observe(observations)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Apply ``action`` to the learning AUV and the scripted actions to its live teammates.

        Returns:
            ``(observation, reward, terminated, truncated, info)`` of the learning AUV.
        """
        live = self.parallel_env.agents
        scripted = self.others.act(self.parallel_env.team_view())[0]
        index = {a: i for i, a in enumerate(self.agents)}
        actions = {a: (action if a == self.agent else scripted[index[a]]) for a in live}
        observations, rewards, terms, truncs, _ = self.parallel_env.step(actions)
        self._observe_others(observations)
        self._store(observations)
        info: dict[str, Any] = {"alive": self._alive()}
        if not self.parallel_env.agents:
            info["episode_metrics"] = self.parallel_env.episode_metrics
        terminated = bool(terms[self.agent])
        truncated = bool(truncs[self.agent])
        if (terminated or truncated) and self.parallel_env.agents:
            # The learner is gone but its teammates go on: finish their episode so the metrics are complete.
            info["episode_metrics"] = self._finish_others()
        return self._obs[self.agent_index].copy(), float(rewards[self.agent]), terminated, truncated, info

    def _finish_others(self) -> dict[str, Any]:
        """Run the scripted teammates to the end of the PettingZoo episode; its metrics."""
        index = {a: i for i, a in enumerate(self.agents)}
        while self.parallel_env.agents:
            scripted = self.others.act(self.parallel_env.team_view())[0]
            observations, _, _, _, _ = self.parallel_env.step({a: scripted[index[a]] for a in self.parallel_env.agents})
            self._observe_others(observations)
        metrics = self.parallel_env.episode_metrics
        assert metrics is not None  # the loop ran the episode to its end
        return metrics


def register_envs() -> None:
    """Register ``AUVCapture-v0`` (with its vector entry point) and ``AUVCaptureSingle-v0`` with Gymnasium (once; no torch)."""
    registry = gym.envs.registration.registry
    if CENTRALIZED_ID not in registry:
        gym.register(
            id=CENTRALIZED_ID,
            entry_point="auv_capture_env.rl.gym_envs:CentralizedAUVCaptureEnv",
            # make_vec(..., vectorization_mode="vector_entry_point"): the batched env, same single spaces.
            vector_entry_point="auv_capture_env.vector.gym:make_gymnasium_vector",
        )
    if SINGLE_ID not in registry:
        gym.register(id=SINGLE_ID, entry_point="auv_capture_env.rl.gym_envs:SingleAUVCaptureEnv")
