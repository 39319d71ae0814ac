"""SB3's ``VecNormalize`` with a floor under the observation variance (needs SB3).

Plain ``VecNormalize`` divides by ``sqrt(var + epsilon)``. An input that is
constant in the training scenario (the current where there is none, a static
target's velocity, the teammates' alive flags while nobody is scrapped) has
a running variance of about 1e-11, so after training any change of it is
multiplied by about 10^4 and clipped: a policy trained without a current
reads a current of 0.01 as a saturated input. :class:`FlooredVecNormalize`
divides by ``sqrt(max(var, var_floor) + epsilon)`` instead, during training
and in the exported numpy forward pass
(:class:`~auv_capture_env.policies.pretrained.PretrainedWeights` stores the
floor as ``obs_var_floor``). The default floor and why it is that value:
:data:`~auv_capture_env.policies.pretrained.DEFAULT_OBS_VAR_FLOOR`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from auv_capture_env.policies.pretrained import DEFAULT_OBS_VAR_FLOOR

__all__ = ["FlooredVecNormalize"]


class FlooredVecNormalize(VecNormalize):
    """``VecNormalize`` whose observation divisor is ``sqrt(max(var, var_floor) + epsilon)``.

    Args:
        venv: The env to wrap.
        var_floor: The smallest variance divided by (0 gives plain ``VecNormalize``).
        **kwargs: ``VecNormalize``'s arguments (``norm_obs``, ``norm_reward``, ``gamma``, ...).

    Raises:
        ValueError: ``var_floor`` is negative or not finite.
    """

    def __init__(self, venv: VecEnv, var_floor: float = DEFAULT_OBS_VAR_FLOOR, **kwargs: Any) -> None:
        if not (np.isfinite(var_floor) and var_floor >= 0):
            raise ValueError(f"var_floor must be finite and >= 0, got {var_floor}")
        super().__init__(venv, **kwargs)
        self.var_floor = float(var_floor)

    def _divisor(self, obs_rms: RunningMeanStd) -> np.ndarray:
        return np.sqrt(np.maximum(obs_rms.var, self.var_floor) + self.epsilon)

    def _normalize_obs(self, obs: np.ndarray, obs_rms: RunningMeanStd) -> np.ndarray:
        return np.clip((obs - obs_rms.mean) / self._divisor(obs_rms), -self.clip_obs, self.clip_obs)

    def _unnormalize_obs(self, obs: np.ndarray, obs_rms: RunningMeanStd) -> np.ndarray:
        return obs * self._divisor(obs_rms) + obs_rms.mean
