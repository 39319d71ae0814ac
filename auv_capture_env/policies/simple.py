"""Floor policies: ``greedy`` (straight to the assigned capture point) and ``random``."""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.kinematics import DISCRETE_SPEEDS, DISCRETE_TURNS
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.policies.base import register_policy
from auv_capture_env.policies.controller import ground_velocity_to_action

__all__ = ["GreedyPolicy", "RandomPolicy"]

_DISCRETE_ACTIONS = len(DISCRETE_SPEEDS) * len(DISCRETE_TURNS)


class GreedyPolicy:
    """Head straight for the assigned capture point, ignoring obstacles.

    The desired ground velocity points at the capture point, with the speed
    capped so that the AUV lands on it instead of overshooting. With
    ``compensate_current`` the measured current is subtracted, so the
    water-relative command makes the ground track follow that line while the
    AUV can out-swim the current (a plain vector subtraction, not the paper's
    VVS with its infeasibility handling). AUVs without a point hold still.

    Args:
        compensate_current: Subtract the measured current from the command.
    """

    name = "greedy"

    def __init__(self, compensate_current: bool = True) -> None:
        self.compensate_current = compensate_current
        self._config: EnvConfig | None = None

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic
        """Remember the config (limits and action mode)."""
        self._config = config

    def desired_ground_velocity(self, view: TeamView) -> tuple[np.ndarray, np.ndarray]:
        """Straight at the capture point at top speed, slowing to land on it (``(B, N)`` each)."""
        vmax = (self._config or view.config).auv.max_speed
        gx = view.point_x - view.x
        gy = view.point_y - view.y
        scale = np.minimum(1.0, vmax / np.maximum(np.hypot(gx, gy), 1e-9))
        return gx * scale, gy * scale

    def act(self, view: TeamView) -> np.ndarray:
        """Actions ``(B, N, ...)`` for every AUV."""
        cfg = self._config or view.config
        return ground_velocity_to_action(cfg, view, *self.desired_ground_velocity(view), self.compensate_current)


class RandomPolicy:
    """Uniformly random actions from the env's action space, drawn from the policy's generator."""

    name = "random"

    def __init__(self) -> None:
        self._config: EnvConfig | None = None
        self._rng = np.random.default_rng(0)

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Keep the config and the generator for this episode."""
        self._config = config
        self._rng = rng

    def act(self, view: TeamView) -> np.ndarray:
        """Actions ``(B, N, ...)`` for every AUV."""
        cfg = self._config or view.config
        shape = view.x.shape
        if cfg.action_mode == "discrete":
            return self._rng.integers(0, _DISCRETE_ACTIONS, size=shape)
        return self._rng.uniform(-1.0, 1.0, size=(*shape, 2)).astype(np.float32)


register_policy("greedy", GreedyPolicy, "straight to the assigned capture point with current subtraction (floor)")
register_policy("random", RandomPolicy, "uniformly random actions (floor)")
