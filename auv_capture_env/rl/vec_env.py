"""Parameter sharing for Stable-Baselines3: one SB3 ``VecEnv`` slot per AUV of B worlds.

:class:`AUVCaptureSB3VecEnv` sits on the batched
:class:`~auv_capture_env.vector.AUVCaptureVectorEnv` (B worlds stepped as
whole arrays) and shows SB3 ``num_envs = B * N`` slots, slot ``k = b * N + i``
being AUV ``i`` of world ``b``. One SB3 policy therefore drives every AUV
(parameter sharing); each slot's observation is that AUV's own vector and its
reward that AUV's own reward. Worlds reset on their own when their episode
ends (the vector env auto-resets them).

Scrapped AUVs (frozen "ghost" slots)
------------------------------------

SB3 needs a fixed number of slots, but an AUV that collides is scrapped
while the rest of its world may go on (when more AUVs than capture points
remain). Its slot is then handled like this:

* At the scrapping step the slot reports ``done = True`` with the step's
  reward (the collision penalty included), ``terminal_observation`` = its
  last observation, ``TimeLimit.truncated = False`` (a true end: nothing is
  bootstrapped from it), and ``infos[k]["episode"]`` with the AUV's return,
  length and time. SB3 therefore sees a finished episode and treats the next
  observation of the slot as the start of a new one.
* Until its world resets, the slot is a *ghost*: its observation stays
  frozen at that last observation, its action is ignored, its reward is 0,
  ``done`` is ``False`` and ``infos[k]["ghost"] = True`` marks every such
  transition.
* When the world resets, the ghost's pseudo-episode ends: ``done = True``,
  ``terminal_observation`` = the frozen observation, ``TimeLimit.truncated =
  False``, ``ghost = True`` and no ``episode`` entry; the returned
  observation is the AUV's first one of the new episode.

Why this is correct for PPO's GAE: the real episode of the AUV ends with a
true terminal, so its advantages never bootstrap through the ghost steps;
the ghost steps form an episode of their own (constant observation, reward
0, true terminal), so their own value target is 0, the value of a wreck, and
GAE never crosses from one slot-episode into another. Left in the batch
(plain SB3), ghost samples only pull the value of a wreck's observation to 0
and add zero-mean noise to the policy loss; with
:class:`~auv_capture_env.rl.buffers.MaskedRolloutBuffer` and
:class:`~auv_capture_env.rl.buffers.GhostMaskCallback` (what
``baselines/train_sb3.py`` uses) they are dropped from PPO's losses
altogether. For off-policy algorithms (SAC, TD3) ghost transitions enter the
replay buffer as "wreck stays a wreck, reward 0", consistent with a value of 0.

Episode statistics
------------------

The adapter reports SB3's episode records itself, one per AUV episode
(``infos[k]["episode"] = {"r", "l", "t"}``, as SB3's ``Monitor`` writes
them), so SB3's logger (``rollout/ep_rew_mean``) and callbacks see them: do
not wrap it in ``VecMonitor``, which would also count the ghosts'
pseudo-episodes. Once per world episode, on slot ``b * N`` (AUV 0 of world
``b``), ``infos`` also carry ``episode_metrics`` (the env's shared metrics:
success, steps, capture time, path length, energy, collisions) and
``is_success``, which SB3 logs as ``rollout/success_rate``. Every slot's
info has ``world`` and ``auv`` when it ends an episode.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.vector.infos import final_metrics_of

__all__ = ["AUVCaptureSB3VecEnv"]


def _make_vector_env(
    num_worlds: int, config: EnvConfig | Mapping[str, Any] | None, scenario: str | None, sections: Any
):
    from auv_capture_env.vector import AUVCaptureVectorEnv

    return AUVCaptureVectorEnv(num_worlds, config=config, scenario=scenario, **sections)


class AUVCaptureSB3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` with one slot per AUV of ``num_worlds`` worlds (parameter sharing).

    Args:
        num_worlds: Worlds B stepped together (SB3 sees ``B * N`` envs).
        scenario: A shipped scenario name or a YAML path (not with ``config``).
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        vector_env: An existing :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`
            to wrap instead of building one (then give no other argument).
        **sections: Config sections merged on top, as in ``parallel_env``.
            ``threads=T`` goes to :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`
            (its world-loop kernels on ``T`` threads).

    Raises:
        ValueError: ``grid.enabled`` (only the vector observation is supported),
            or conflicting arguments.

    Example:
        >>> from stable_baselines3 import PPO
        >>> venv = AUVCaptureSB3VecEnv(num_worlds=4, scenario="random_easy")
        >>> model = PPO("MlpPolicy", venv, n_steps=64).learn(1024)  # doctest: +SKIP
    """

    def __init__(
        self,
        num_worlds: int = 1,
        *,
        scenario: str | None = None,
        config: EnvConfig | Mapping[str, Any] | None = None,
        vector_env: Any = None,
        **sections: Any,
    ) -> None:
        if vector_env is None:
            vector_env = _make_vector_env(num_worlds, config, scenario, sections)
        elif config is not None or scenario is not None or sections:
            raise ValueError("give either vector_env= or the arguments to build one, not both")
        self.vector_env = vector_env
        self.config: EnvConfig = vector_env.config
        if self.config.grid.enabled:
            raise ValueError("AUVCaptureSB3VecEnv supports the vector observation only; leave grid.enabled off")
        self.num_worlds = int(vector_env.num_envs)
        self.num_agents = int(vector_env.num_agents)
        b, n = self.num_worlds, self.num_agents
        self.render_mode: str | None = None
        obs_space = vector_env.single_observation_space
        act_space = vector_env.single_action_space
        self._discrete = isinstance(act_space, spaces.Discrete)
        super().__init__(b * n, obs_space, act_space)
        self._obs = np.zeros((b * n, *obs_space.shape), dtype=np.float32)
        self._ghost = np.zeros(b * n, dtype=bool)
        self._ep_return = np.zeros(b * n)
        self._ep_length = np.zeros(b * n, dtype=np.int64)
        self._t_start = time.time()
        self._actions: np.ndarray | None = None
        self._world = np.repeat(np.arange(b), n)
        self._auv = np.tile(np.arange(n), b)

    # ------------------------------------------------------------ VecEnv API
    def reset(self) -> VecEnvObs:
        """Reset every world (with the seed from :meth:`seed`, if one was set); observations ``(B * N, D)``."""
        seed = self._seeds[0]
        obs, _ = self.vector_env.reset(seed=seed) if seed is not None else self.vector_env.reset()
        self._reset_seeds()
        self._reset_options()
        self._obs[:] = np.asarray(obs, dtype=np.float32).reshape(self._obs.shape)
        self._ghost[:] = False
        self._ep_return[:] = 0.0
        self._ep_length[:] = 0
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        """Remember the actions ``(B * N, 2)`` (or ``(B * N,)`` for ``discrete``) for :meth:`step_wait`."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every world; see the module docstring for what scrapped slots report.

        Returns:
            ``(observations (B * N, D), rewards (B * N,), dones (B * N,), infos)``.
        """
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        b, n = self.num_worlds, self.num_agents
        actions: np.ndarray
        if self._discrete:
            actions = self._actions.reshape(b, n).astype(np.int64, copy=False)
        else:
            actions = self._actions.reshape(b, n, -1)
        self._actions = None
        obs, rewards, terms, truncs, vinfos = self.vector_env.step(actions)
        obs = np.array(obs, dtype=np.float32).reshape(self._obs.shape)  # a copy: frozen rows are written in
        rewards = np.asarray(rewards, dtype=np.float64).reshape(-1)
        terms = np.asarray(terms, dtype=bool).reshape(-1)
        truncs = np.asarray(truncs, dtype=bool).reshape(-1)
        world_done = np.repeat(np.asarray(vinfos["episode_done"], dtype=bool), n)
        final_obs = vinfos["final_observation"]
        ended_worlds = np.flatnonzero(vinfos["episode_done"])
        metrics_of = dict(
            zip(ended_worlds.tolist(), final_metrics_of(vinfos["final_metrics"], ended_worlds), strict=True)
        )

        ghost = self._ghost  # slots whose AUV was already scrapped before this step (actions ignored)
        live = ~ghost
        out_rewards = np.where(live, rewards, 0.0).astype(np.float32)
        self._ep_return[live] += rewards[live]
        self._ep_length[live] += 1
        ended = live & (terms | truncs | world_done)  # real AUV episodes that end now
        ghost_ended = ghost & world_done  # ghost pseudo-episodes that end now
        dones = ended | ghost_ended
        scrapped_now = ended & ~world_done

        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for k in np.flatnonzero(ghost):
            infos[k]["ghost"] = True
        now = round(time.time() - self._t_start, 6)
        for k in np.flatnonzero(dones):  # at the API edge: one dict per finished slot
            info = infos[k]
            w = int(self._world[k])
            info["world"], info["auv"] = w, int(self._auv[k])
            info["TimeLimit.truncated"] = bool(truncs[k] and not terms[k] and ended[k])
            if ghost_ended[k]:
                info["terminal_observation"] = self._obs[k].copy()  # the frozen observation
            else:
                terminal = final_obs.reshape(self._obs.shape)[k] if world_done[k] else obs[k]
                info["terminal_observation"] = np.asarray(terminal, dtype=np.float32).copy()
                info["episode"] = {"r": float(self._ep_return[k]), "l": int(self._ep_length[k]), "t": now}
            if world_done[k] and self._auv[k] == 0:
                info["episode_metrics"] = metrics_of[w]
                info["is_success"] = bool(metrics_of[w]["success"])
        self._ep_return[dones] = 0.0
        self._ep_length[dones] = 0
        # New observations: the world's (reset worlds included), except ghosts that stay frozen; an AUV
        # scrapped now keeps its last observation, which becomes its frozen one.
        still_ghost = ghost & ~world_done
        obs[still_ghost] = self._obs[still_ghost]
        self._obs = obs
        self._ghost = still_ghost | scrapped_now
        return self._obs.copy(), out_rewards, dones, infos

    def close(self) -> None:
        """Close the vector env."""
        self.vector_env.close()

    def _get_target(self, attr_name: str) -> Any:
        if hasattr(self.vector_env, attr_name):
            return self.vector_env
        if attr_name in self.__dict__:
            return self
        raise AttributeError(f"neither the vector env nor the adapter has an attribute {attr_name!r}")

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute (one value for all the slots), repeated per index."""
        value = getattr(self._get_target(attr_name), attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:  # noqa: ARG002 - one env
        """Set an attribute of the vector env (shared by every slot, whatever ``indices``)."""
        setattr(self.vector_env, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        """Call a method of the vector env once; its result repeated per index."""
        result = getattr(self.vector_env, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:  # noqa: ARG002
        """No slot is a Gymnasium env, so none is wrapped."""
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        """Rendering is not supported by the batched env's adapter; ``None`` per slot."""
        return [None for _ in range(self.num_envs)]

    # ------------------------------------------------------------ extras
    @property
    def ghost_mask(self) -> np.ndarray:
        """``(B * N,)`` bool: slots that are ghosts now (their next action will be ignored)."""
        return self._ghost.copy()
