"""Gymnasium ``VectorEnv`` face of :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.vector.infos import read_only
from auv_capture_env.vector.vector_env import AUVCaptureVectorEnv

__all__ = ["AUVCaptureGymVectorEnv", "make_gymnasium_vector"]


class AUVCaptureGymVectorEnv(VectorEnv):
    """Gymnasium ``VectorEnv`` whose sub-environments are the worlds of an :class:`AUVCaptureVectorEnv`.

    Each sub-environment is one world with all its agents: its observation
    is ``(N, D)`` float32 and its action ``(N, 2)`` (``Box``) or ``(N,)``
    (``MultiDiscrete``); with ``flatten=True`` they are laid end to end,
    ``(N * D,)`` and ``(2 N,)``, the spaces of the single-agent
    ``AUVCapture-v0`` (what ``gymnasium.make_vec("AUVCapture-v0", ...)``
    builds). Its reward is the team reward, the sum of the agents' rewards
    (float64); ``terminations[b]`` is true when the world's mission ended
    (success or failure), ``truncations[b]`` when it reached ``max_steps``.

    Autoreset follows the wrapped env's ``autoreset_mode``, exposed as
    :attr:`autoreset_mode` (a Gymnasium ``AutoresetMode``, also in
    ``metadata``), with Gymnasium's info conventions:

    * ``SAME_STEP``: in a step where some world ended, ``infos["final_obs"]``
      (an object array, ``None`` for the other worlds, mask
      ``infos["_final_obs"]``) holds its last observation and
      ``infos["final_info"]["episode_metrics"]`` its episode metrics, as
      arrays over the worlds with a mask per key (Gymnasium's vector info
      layout, the vector env's ``final_metrics``). Steps where no world
      ended have no such keys.
    * ``NEXT_STEP``: the step that ends a world returns its last observation
      and ``infos["episode_metrics"]`` (same layout, masked to the ended
      worlds); the next step restarts it (its action ignored, reward 0).

    All the per-agent arrays of :class:`AUVCaptureVectorEnv`'s infos are
    passed through (``agent_rewards`` adds the per-agent rewards).

    Args:
        env: The vector env to expose.
        flatten: Lay each world's agents end to end (the spaces of
            ``AUVCapture-v0``).
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012 - Gymnasium's convention

    def __init__(self, env: AUVCaptureVectorEnv, flatten: bool = False) -> None:
        self._every = read_only(np.ones(env.num_envs, dtype=bool))
        self.env = env
        self.num_envs = env.num_envs
        self.flatten = flatten
        self.autoreset_mode = AutoresetMode[env.autoreset_mode.upper()]
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        n = env.num_agents
        obs_space = env.single_observation_space
        if not isinstance(obs_space, spaces.Box):
            raise ValueError("AUVCaptureGymVectorEnv supports the vector observation only; leave grid.enabled off")
        obs_shape = (n * obs_space.shape[0],) if flatten else (n, *obs_space.shape)
        reps = (n,) if flatten else (n, 1)
        self.single_observation_space = spaces.Box(
            np.tile(obs_space.low, reps).reshape(obs_shape),
            np.tile(obs_space.high, reps).reshape(obs_shape),
            dtype=np.float32,
        )
        act = env.single_action_space
        if isinstance(act, spaces.Discrete):
            self.single_action_space: spaces.Space = spaces.MultiDiscrete(np.full(n, int(act.n)))
        else:
            self.single_action_space = spaces.Box(-1.0, 1.0, shape=(2 * n,) if flatten else (n, 2), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self._obs_shape = (self.num_envs, *obs_shape)
        self._action_shape = env.action_space.shape

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every world; world ``b`` is seeded with ``seed + b`` (a list of seeds is not accepted)."""
        if isinstance(seed, (list, tuple)):
            raise TypeError("seed must be an int or None: world b is seeded with seed + b")
        super().reset(seed=seed)
        obs, infos = self.env.reset(seed=seed, options=options)
        return obs.reshape(self._obs_shape), infos

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every world; see the class docstring for the team reward and the autoreset infos."""
        if self.flatten:
            actions = np.asarray(actions).reshape(self._action_shape)
        obs, rewards, _terms, _truncs, infos = self.env.step(actions)
        done = infos["episode_done"]
        infos = dict(infos)
        infos["agent_rewards"], infos["_agent_rewards"] = rewards, self._every
        if done.any():  # Gymnasium's keys of ended episodes, only in steps where some world ended
            metrics = {"episode_metrics": infos["final_metrics"], "_episode_metrics": done.copy()}
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                final_obs = np.full(self.num_envs, None, dtype=object)
                ended_obs = infos["final_observation"].reshape(self._obs_shape)
                for b in np.flatnonzero(done).tolist():  # one array per ended world, as Gymnasium gives them
                    final_obs[b] = ended_obs[b]
                infos.update(final_obs=final_obs, _final_obs=done.copy(), final_info=metrics, _final_info=done.copy())
            else:
                infos.update(metrics)
        team = rewards.sum(axis=1, dtype=np.float64)
        return (
            obs.reshape(self._obs_shape),
            team,
            infos["episode_terminated"].copy(),
            infos["episode_truncated"].copy(),
            infos,
        )

    def close_extras(self, **kwargs: Any) -> None:  # noqa: ARG002 - the signature of VectorEnv.close_extras
        """Close the wrapped env."""
        self.env.close()


def make_gymnasium_vector(
    num_envs: int = 1,
    render_mode: str | None = None,
    config: EnvConfig | Mapping[str, Any] | None = None,
    scenario: str | None = None,
    autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
    **sections: Any,
) -> AUVCaptureGymVectorEnv:
    """The vector entry point of ``AUVCapture-v0``: ``num_envs`` worlds in one batched env, flat spaces.

    ``gymnasium.make_vec("AUVCapture-v0", num_envs=B, vectorization_mode="vector_entry_point", ...)``
    calls this. Each sub-environment has the spaces of ``gymnasium.make("AUVCapture-v0")``.
    The autoreset mode is Gymnasium's default, ``next_step`` (what its
    ``SyncVectorEnv`` does and what its vector wrappers such as
    ``NormalizeObservation`` require), unless ``autoreset_mode`` says otherwise.

    Args:
        num_envs: Number of worlds.
        render_mode: Only ``None`` (the batched env does not render).
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        scenario: A shipped scenario name or a YAML path (not with ``config``).
        autoreset_mode: ``"next_step"`` (the default) or ``"same_step"`` (a string or Gymnasium's enum).
        **sections: Config sections merged on top, as in ``parallel_env``.
            ``threads=T`` goes to :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`
            (its world-loop kernels on ``T`` threads).

    Raises:
        ValueError: A render mode, or an unknown autoreset mode.
    """
    if render_mode is not None:
        raise ValueError(
            f"the batched env does not render; got render_mode={render_mode!r} (use vectorization_mode='sync')"
        )
    env = AUVCaptureVectorEnv(num_envs, config=config, scenario=scenario, autoreset_mode=autoreset_mode, **sections)
    return AUVCaptureGymVectorEnv(env, flatten=True)
