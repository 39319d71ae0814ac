"""The observation side shared by the learned policies (``sb3:``, ``rllib:`` and ``pretrained:``).

Scripted policies read a :class:`~auv_capture_env.core.views.TeamView`;
a learned one acts on the env's own observation vectors, which
:func:`auv_capture_env.rollout.run_episode` hands over through ``observe()``
after every reset and step. This mixin keeps them as ``(B, N, D)``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from auv_capture_env.core.agents import agent_name
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView

__all__ = ["ObservingPolicy"]


class ObservingPolicy:
    """Holds the last observations of every AUV; subclasses set ``name``, ``_config`` and ``_obs`` in ``reset``."""

    name: str
    _config: EnvConfig | None = None
    _obs: np.ndarray | None = None  # (B, N, D) float32

    def observe(self, observations: Mapping[str, np.ndarray] | np.ndarray) -> None:
        """The env's observations: the per-agent dict of the parallel env, or an array ``(B, N, D)``.

        Agents missing from the dict (scrapped) keep their last observation;
        their actions are ignored by the env.
        """
        if self._config is None or self._obs is None:
            raise RuntimeError("observe() called before reset()")
        if isinstance(observations, np.ndarray):
            self._obs = np.asarray(observations, dtype=np.float32).reshape(-1, *self._obs.shape[1:]).copy()
            return
        for i in range(self._config.auv.count):  # at the API edge
            obs = observations.get(agent_name(i))
            if obs is not None:
                self._obs[0, i] = obs

    def _observed(self, view: TeamView) -> tuple[np.ndarray, EnvConfig]:
        """The stored ``(B, N, D)`` observations, checked against the view's shape."""
        if self._obs is None or self._config is None:
            raise RuntimeError("act() called before reset() and observe()")
        b, n, _ = self._obs.shape
        if view.x.shape != (b, n):
            raise ValueError(f"the view has {view.x.shape} AUVs but the observations {(b, n)}: call observe() first")
        return self._obs, self._config
