"""MAPPO on Stable-Baselines3: a shared actor on each AUV's observation, a critic that also reads ``env.state()``.

SB3 has no centralized critic. Two ways were open: train through a MARL
library (RLlib's multi-agent PPO with a custom model, or a standalone MAPPO
code base), or add the critic on SB3's own policy classes. This module does
the latter, because it keeps everything else the IPPO recipes use (the
batched adapter with B * N slots, the ghost-slot masking of
:mod:`auv_capture_env.rl.buffers`, ``VecNormalize``, the callbacks, the
evaluation and the numpy export) and so makes IPPO and MAPPO differ in the
critic only:

* :class:`CentralStateVecEnv` is the parameter-sharing adapter
  :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv` whose every slot's
  observation is the AUV's own vector (D values) followed by its world's
  global state (``vector_env.state()``, S values, layout ``state_spec``);
* :class:`CentralCriticPolicy` is SB3's ``ActorCriticPolicy`` with an MLP
  extractor whose actor network reads only the first D values and whose
  critic network reads all D + S. The actor is therefore exactly IPPO's
  and exports with :func:`auv_capture_env.rl.export.export_policy` to a
  file that needs only the agent's observation.

One approximation: the terminal observation of a slot whose world ended
(SB3 bootstraps the value of truncated episodes from it) carries the state
before the last step, since the vector env has already reset that world when
the step returns; the own-observation part is exact.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn
from torch import nn

from auv_capture_env.rl.vec_env import AUVCaptureSB3VecEnv

__all__ = ["CentralCriticPolicy", "CentralStateVecEnv", "SplitMlpExtractor"]


class CentralStateVecEnv(AUVCaptureSB3VecEnv):
    """The parameter-sharing adapter with the world's global state appended to every slot's observation.

    Observations are ``(B * N, D + S)``: ``[:D]`` the AUV's own vector,
    ``[D:]`` its world's ``state()``. Arguments are those of
    :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`.
    """

    def __init__(self, num_worlds: int = 1, **kwargs: Any) -> None:
        super().__init__(num_worlds, **kwargs)
        own = self.observation_space
        spec = self.vector_env.state_spec
        assert isinstance(own, spaces.Box)
        self.own_size = int(own.shape[0])
        self.state_size = int(spec.size)
        self.observation_space = spaces.Box(
            np.concatenate([own.low, spec.low]).astype(np.float32),
            np.concatenate([own.high, spec.high]).astype(np.float32),
            dtype=np.float32,
        )
        self._state = np.zeros((self.num_envs, self.state_size), dtype=np.float32)

    def _world_state(self) -> np.ndarray:
        """``(B * N, S)``: each slot's world state."""
        state = np.asarray(self.vector_env.state(), dtype=np.float32)
        return np.repeat(state, self.num_agents, axis=0)

    def reset(self) -> VecEnvObs:
        """Reset every world; observations ``(B * N, D + S)``."""
        own = super().reset()
        self._state = self._world_state()
        return np.concatenate([np.asarray(own), self._state], axis=1)

    def step_wait(self) -> VecEnvStepReturn:
        """Step every world; observations and terminal observations carry the world state."""
        before = self._state
        own, rewards, dones, infos = super().step_wait()
        self._state = self._world_state()
        for k in np.flatnonzero(dones):  # at the API edge
            terminal = infos[k].get("terminal_observation")
            if terminal is not None:
                infos[k]["terminal_observation"] = np.concatenate([terminal, before[k]])
        return np.concatenate([np.asarray(own), self._state], axis=1), rewards, dones, infos


class SplitMlpExtractor(nn.Module):
    """SB3's ``MlpExtractor`` with an actor on ``features[..., :actor_dim]`` and a critic on all features.

    Args:
        feature_dim: D + S, the whole observation.
        actor_dim: D, the agent's own observation.
        net_arch: Hidden widths, the same for the actor and the critic.
        activation_fn: Activation class after every hidden layer.
    """

    def __init__(self, feature_dim: int, actor_dim: int, net_arch: list[int], activation_fn: type[nn.Module]) -> None:
        super().__init__()
        self.actor_dim = actor_dim

        def mlp(width: int) -> nn.Sequential:
            layers: list[nn.Module] = []
            for w in net_arch:
                layers += [nn.Linear(width, w), activation_fn()]
                width = w
            return nn.Sequential(*layers)

        self.policy_net = mlp(actor_dim)
        self.value_net = mlp(feature_dim)
        self.latent_dim_pi = net_arch[-1] if net_arch else actor_dim
        self.latent_dim_vf = net_arch[-1] if net_arch else feature_dim

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """``(actor latent, critic latent)``."""
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        """The actor's latent, from the agent's own observation only."""
        return self.policy_net(features[..., : self.actor_dim])

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        """The critic's latent, from the observation and the global state."""
        return self.value_net(features)


class CentralCriticPolicy(ActorCriticPolicy):
    """``ActorCriticPolicy`` whose actor reads the first ``actor_dim`` observation values and critic all of them.

    Args:
        *args: Those of ``ActorCriticPolicy``.
        actor_dim: D, the agent's own observation size (``CentralStateVecEnv.own_size``).
        **kwargs: Those of ``ActorCriticPolicy``; ``net_arch`` is a list of hidden widths.
    """

    def __init__(self, *args: Any, actor_dim: int, **kwargs: Any) -> None:
        self.actor_dim = int(actor_dim)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        arch = self.net_arch if isinstance(self.net_arch, list) else list(self.net_arch.get("pi", [64, 64]))
        self.mlp_extractor = SplitMlpExtractor(  # type: ignore[assignment]  # same interface as MlpExtractor
            self.features_dim, self.actor_dim, list(arch), self.activation_fn
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["actor_dim"] = self.actor_dim
        return data
