"""Deprecated first version of the environment; use :mod:`auv_capture_env.auv_capture_v1`.

v0's dynamics, observations and rewards are v1's. Only its infos differ, and
this module keeps them as they were: ``reward_parts`` a dict, ``collision_kind``
a name, ``agent_metrics`` in the info of an agent that leaves and
``episode_metrics`` in the infos of the last step, and only ``assigned_point``
at ``reset``. Such infos have keys that come and go, which TorchRL, BenchMARL
and AgileRL cannot read; v1 keeps the metrics as attributes of the env.
Every constructor here warns with a ``DeprecationWarning``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import Any, ClassVar

from pettingzoo import AECEnv
from pettingzoo.utils.conversions import parallel_to_aec

from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.env.infos import COLLISION_KINDS, REWARD_PARTS
from auv_capture_env.env.parallel_env import AUVCaptureEnv

__all__ = ["AUVCaptureEnvV0", "env", "parallel_env", "raw_env"]


class AUVCaptureEnvV0(AUVCaptureEnv):
    """:class:`~auv_capture_env.env.parallel_env.AUVCaptureEnv` with the infos of v0 (deprecated)."""

    metadata: ClassVar[dict[str, Any]] = {**AUVCaptureEnv.metadata, "name": "auv_capture_v0"}

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        warnings.warn(
            "auv_capture_v0 is deprecated: use auv_capture_v1 (the same dynamics; infos with fixed numeric "
            "keys, metrics in env.episode_metrics and env.agent_metrics)",
            DeprecationWarning,
            stacklevel=3,
        )
        super().__init__(*args, **kwargs)

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict, dict]:
        """Start an episode; infos hold ``assigned_point`` only, as in v0."""
        obs, infos = super().reset(seed=seed, options=options)
        return obs, {a: {"assigned_point": info["assigned_point"]} for a, info in infos.items()}

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """Advance one step; infos as in v0 (see the module docstring)."""
        gone = [a for a in actions if a in self._index and a not in self.agents]
        if gone:  # v0 refused them; v1 ignores them
            raise InvalidActionError(f"actions for agents {gone} that are no longer active (terminated or truncated)")
        obs, rewards, terms, truncs, infos = super().step(actions)
        ended = not self.agents
        by_truncation = any(truncs.values())
        for agent, info in infos.items():
            info["reward_parts"] = dict(zip(REWARD_PARTS, info["reward_parts"].tolist(), strict=True))
            info["collision_kind"] = COLLISION_KINDS[info["collision_kind"]]
            if terms[agent] or truncs[agent]:
                info["agent_metrics"] = self.agent_metrics[agent]
            # v0 gave the episode's metrics to every agent of its last step, except one
            # scrapped in the step that the time limit ended.
            if ended and (not info["collided"] or not by_truncation):
                info["episode_metrics"] = self.episode_metrics
        return obs, rewards, terms, truncs, infos


def parallel_env(**kwargs: Any) -> AUVCaptureEnvV0:
    """The deprecated v0 parallel env; keyword arguments as in :class:`AUVCaptureEnv`."""
    return AUVCaptureEnvV0(**kwargs)


def raw_env(**kwargs: Any) -> AECEnv:
    """The deprecated v0 AEC env, converted from the parallel one by PettingZoo."""
    return parallel_to_aec(AUVCaptureEnvV0(**kwargs))


def env(**kwargs: Any) -> AECEnv:
    """The deprecated v0 AEC env (same as :func:`raw_env`)."""
    return raw_env(**kwargs)
