"""Policy wrappers: VVS current compensation around any policy that plans a ground velocity.

A policy that exposes ``desired_ground_velocity(view) -> (vx, vy)`` (the
velocity over ground it wants, before any current compensation; ``greedy``,
``apf`` and ``astar`` do) can be wrapped so that the paper's VVS, instead of
the policy's own compensation, turns that plan into actions. This separates
current compensation from path planning in comparisons
(``apf`` against ``apf+vvs``).
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.controller import ground_velocity_to_action

__all__ = ["GroundVelocityPolicy", "VVSWrapper"]


class GroundVelocityPolicy(Protocol):
    """A policy whose plan is a ground velocity per AUV."""

    name: str

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Prepare for a new episode."""

    def desired_ground_velocity(self, view: TeamView) -> tuple[np.ndarray, np.ndarray]:
        """``(vx, vy)``, each ``(B, N)``: the wanted velocity over ground."""


class VVSWrapper:
    """Drive any :class:`GroundVelocityPolicy` with VVS current compensation.

    The wrapped policy's own ``act`` (and its own compensation) is not used:
    its ``desired_ground_velocity`` goes through
    :func:`~auv_capture_env.policies.controller.compensate` with
    ``mode="vvs"``. Other attributes (``planned_paths``, ``overlays``, ...)
    are the wrapped policy's.

    Args:
        policy: The planner to wrap.
        name: The wrapper's name (default ``"<policy name>+vvs"``).

    Raises:
        TypeError: ``policy`` has no ``desired_ground_velocity``.
    """

    def __init__(self, policy: GroundVelocityPolicy, name: str | None = None) -> None:
        if not callable(getattr(policy, "desired_ground_velocity", None)):
            raise TypeError(f"{type(policy).__name__} has no desired_ground_velocity(view); VVS cannot wrap it")
        self.policy = policy
        self.name = name or f"{policy.name}+vvs"
        self._config: EnvConfig | None = None

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Reset the wrapped policy."""
        self._config = config
        self.policy.reset(config, rng)

    def act(self, view: TeamView) -> np.ndarray:
        """The wrapped plan, compensated with VVS, as actions."""
        cfg = self._config or view.config
        vx, vy = self.policy.desired_ground_velocity(view)
        return ground_velocity_to_action(cfg, view, vx, vy, "vvs")

    def __getattr__(self, item: str) -> Any:
        # Only called for attributes the wrapper lacks: planned_paths, overlays, ...
        return getattr(self.__dict__["policy"], item)
