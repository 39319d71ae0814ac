"""Training on a scenario family: every world's config is drawn afresh for every episode (needs SB3).

:class:`FamilyVecEnv` is a parameter-sharing SB3 ``VecEnv`` like
:class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv` (slot ``b * N + i``
is AUV ``i`` of world ``b``), but each world is a one-world
:class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv` of its own, so that
its config can differ from the others': when a world's episode ends, a new
member of the family is drawn (:func:`~auv_capture_env.scenarios.families.draw_config`
with this env's generator) and the world restarts in it. Everything a slot
reports (ghosts, terminal observations, episode records, metrics) is what
the one-world adapter reports; see its module for the ghost slots.

Stepping B one-world envs costs more than one B-world batch (measured on the
2-core AMD EPYC: 20 ms against 3.4 ms per step for 64 worlds of
``random_easy``), the price of a config per world; a new member costs about
25 ms to build and reset, once per episode.

The observation space is unbounded: the members' declared bounds differ (a
stronger current widens the current field's), the layout does not.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.policies.pretrained import config_fields
from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv
from auv_capture_env.scenarios.families import Family, draw_config, load_family

__all__ = ["FamilyVecEnv"]


class FamilyVecEnv(VecEnv):
    """``num_worlds`` worlds of the families, each redrawn at the end of its episode; SB3 sees ``num_worlds * N`` slots.

    Args:
        families: One :class:`~auv_capture_env.scenarios.families.Family` (or a name or path), or several:
            each episode then picks one of them uniformly, then its member.
        num_worlds: Worlds stepped together.

    Attributes:
        config: The first family's base config (the observation layout every member shares).
        members: The config each world plays now.

    Raises:
        ValueError: No family, no world, or families whose observation layouts or action spaces differ.
    """

    def __init__(self, families: Family | str | Sequence[Family | str], num_worlds: int = 1) -> None:
        given = [families] if isinstance(families, (Family, str)) else list(families)
        self.families = [load_family(f) if isinstance(f, str) else f for f in given]
        if not self.families or num_worlds < 1:
            raise ValueError(f"needs a family and at least one world, got {len(self.families)} and {num_worlds}")
        fields = {f.name: config_fields(f.config) for f in self.families}
        if len({json.dumps(v, sort_keys=True) for v in fields.values()}) > 1:
            raise ValueError(f"the families' observation layouts or action spaces differ: {fields}")
        self.config: EnvConfig = self.families[0].config
        self.num_worlds = int(num_worlds)
        self.num_agents = int(self.config.auv.count)
        self.render_mode: str | None = None
        self._rng = np.random.default_rng()
        self._worlds: list[AUVCaptureSB3VecEnv] = []
        self.members: list[EnvConfig] = []
        probe = AUVCaptureSB3VecEnv(1, config=self.config)
        shape = probe.observation_space.shape
        assert shape is not None
        obs_space = spaces.Box(-np.inf, np.inf, shape, dtype=np.float32)
        act_space = probe.action_space
        probe.close()
        super().__init__(self.num_worlds * self.num_agents, obs_space, act_space)
        self._actions: np.ndarray | None = None

    def _start(self, b: int) -> np.ndarray:
        """Draw a member for world ``b``, start its episode; its observations ``(N, D)``."""
        family = (
            self.families[int(self._rng.integers(len(self.families)))] if len(self.families) > 1 else self.families[0]
        )
        config = draw_config(family, self._rng)
        world = AUVCaptureSB3VecEnv(1, config=config)
        world.seed(int(self._rng.integers(2**31)))
        obs = np.asarray(world.reset())
        if b < len(self._worlds):
            self._worlds[b].close()
            self._worlds[b], self.members[b] = world, config
        else:
            self._worlds.append(world)
            self.members.append(config)
        return obs

    def reset(self) -> VecEnvObs:
        """Draw a member for every world (from the seed of :meth:`seed`, if one was set); observations ``(B * N, D)``."""
        seed = self._seeds[0]
        self._rng = np.random.default_rng(seed)
        self._reset_seeds()
        self._reset_options()
        for world in self._worlds:
            world.close()
        self._worlds, self.members = [], []
        obs = np.concatenate([self._start(b) for b in range(self.num_worlds)])
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        """Remember the actions ``(B * N, ...)`` for :meth:`step_wait`."""
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every world; a world whose episode ended restarts in a new member.

        Returns:
            ``(observations (B * N, D), rewards (B * N,), dones (B * N,), infos)``.
        """
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        n = self.num_agents
        parts = self._actions.reshape(self.num_worlds, n, *self._actions.shape[1:])
        self._actions = None
        obs, rewards, dones, infos = [], [], [], []
        for b, world in enumerate(self._worlds):
            world.step_async(parts[b])
            out, r, d, info = world.step_wait()
            o = np.asarray(out)
            for i in info:
                if "world" in i:
                    i["world"] = b
            if d.all():  # every slot of the world ended: its episode is over, the next one is a new member
                o = self._start(b)
            obs.append(o)
            rewards.append(r)
            dones.append(d)
            infos.extend(info)
        return np.concatenate(obs), np.concatenate(rewards), np.concatenate(dones), infos

    def close(self) -> None:
        """Close every world."""
        for world in self._worlds:
            world.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """This adapter's attribute, repeated per index."""
        value = getattr(self, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:  # noqa: ARG002
        """Set an attribute of this adapter (shared by every slot)."""
        setattr(self, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        """Call a method of this adapter once; its result repeated per index."""
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:  # noqa: ARG002
        """No slot is a Gymnasium env, so none is wrapped."""
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        """Rendering is not supported; ``None`` per slot."""
        return [None for _ in range(self.num_envs)]

    @property
    def ghost_mask(self) -> np.ndarray:
        """``(B * N,)`` bool: slots that are ghosts now."""
        return np.concatenate([w.ghost_mask for w in self._worlds])
