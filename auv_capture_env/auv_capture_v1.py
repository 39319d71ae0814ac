"""Versioned face of the environment: ``env``, ``parallel_env``, ``raw_env``.

>>> from auv_capture_env import auv_capture_v1
>>> env = auv_capture_v1.parallel_env(max_steps=50)
>>> observations, infos = env.reset(seed=0)
>>> sorted(observations)
['auv_0', 'auv_1', 'auv_2', 'auv_3']
"""

from __future__ import annotations

from typing import Any

from pettingzoo import AECEnv
from pettingzoo.utils.conversions import parallel_to_aec

from auv_capture_env.env.parallel_env import AUVCaptureEnv

__all__ = ["AUVCaptureEnv", "env", "parallel_env", "raw_env"]


def parallel_env(**kwargs: Any) -> AUVCaptureEnv:
    """The parallel env; keyword arguments as in :class:`AUVCaptureEnv`."""
    return AUVCaptureEnv(**kwargs)


def raw_env(**kwargs: Any) -> AECEnv:
    """The AEC env, converted from the parallel one by PettingZoo (order-enforced)."""
    return parallel_to_aec(AUVCaptureEnv(**kwargs))


def env(**kwargs: Any) -> AECEnv:
    """The AEC env (same as :func:`raw_env`: PettingZoo's conversion already enforces call order)."""
    return raw_env(**kwargs)
