"""Gymnasium ``VectorEnv`` face of :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from auv_capture_env.vector.vector_env import AUVCaptureVectorEnv

__all__ = ["AUVCaptureGymVectorEnv"]


class AUVCaptureGymVectorEnv(VectorEnv):
    """Gymnasium ``VectorEnv`` whose sub-environments are the worlds of an :class:`AUVCaptureVectorEnv`.

    Each sub-environment is one world with all its agents: its observation
    is ``(N, D)`` float32 and its action ``(N, 2)`` (``Box``) or ``(N,)``
    (``MultiDiscrete``). Its reward is the team reward, the sum of the
    agents' rewards (float64); ``terminations[b]`` is true when the world's
    mission ended (success or failure), ``truncations[b]`` when it reached
    ``max_steps``. Autoreset is ``AutoresetMode.SAME_STEP``: the ended
    world's last observation is ``infos["final_obs"][b]`` (an object array,
    ``None`` elsewhere, mask ``infos["_final_obs"]``) and its episode
    metrics ``infos["final_info"]["episode_metrics"][b]``. All the per-agent
    arrays of :class:`AUVCaptureVectorEnv`'s infos are passed through
    (``agent_rewards`` adds the per-agent rewards).

    Args:
        env: The vector env to expose.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(self, env: AUVCaptureVectorEnv) -> None:
        self.env = env
        self.num_envs = env.num_envs
        n = env.num_agents
        obs_space = env.single_observation_space
        assert isinstance(obs_space, spaces.Box)
        self.single_observation_space = spaces.Box(
            np.broadcast_to(obs_space.low, (n, *obs_space.shape)),
            np.broadcast_to(obs_space.high, (n, *obs_space.shape)),
            dtype=np.float32,
        )
        act = env.single_action_space
        if isinstance(act, spaces.Discrete):
            self.single_action_space = spaces.MultiDiscrete(np.full(n, int(act.n)))
        else:
            self.single_action_space = spaces.Box(-1.0, 1.0, shape=(n, 2), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every world; world ``b`` is seeded with ``seed + b`` (a list of seeds is not accepted)."""
        if isinstance(seed, (list, tuple)):
            raise TypeError("seed must be an int or None: world b is seeded with seed + b")
        super().reset(seed=seed)
        return self.env.reset(seed=seed, options=options)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every world; see the class docstring for the team reward and the final observation."""
        obs, rewards, _terms, _truncs, infos = self.env.step(actions)
        done = infos["episode_done"]
        final_obs = np.full(self.num_envs, None, dtype=object)
        final_metrics = np.full(self.num_envs, None, dtype=object)
        for b in np.flatnonzero(done).tolist():
            final_obs[b] = infos["final_observation"][b]
            final_metrics[b] = infos["final_metrics"][b]
        infos = dict(infos)
        infos["agent_rewards"] = rewards
        infos["final_obs"] = final_obs
        infos["_final_obs"] = done.copy()
        infos["final_info"] = {"episode_metrics": final_metrics, "_episode_metrics": done.copy()}
        infos["_final_info"] = done.copy()
        team = rewards.sum(axis=1, dtype=np.float64)
        return obs, team, infos["episode_terminated"].copy(), infos["episode_truncated"].copy(), infos

    def close_extras(self, **kwargs: Any) -> None:  # noqa: ARG002 - the signature of VectorEnv.close_extras
        """Close the wrapped env."""
        self.env.close()
