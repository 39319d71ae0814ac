"""Reinforcement learning on the env with Stable-Baselines3 (the ``rl`` extra).

Importing this package (which ``import auv_capture_env`` does) never imports
torch: it registers the Gymnasium ids ``AUVCapture-v0`` and
``AUVCaptureSingle-v0`` (:mod:`auv_capture_env.rl.gym_envs`) and the policy
prefix ``sb3:`` (``make_policy("sb3:model.zip")``). The modules that need
Stable-Baselines3 and torch are imported explicitly:

* :mod:`auv_capture_env.rl.vec_env`: :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`,
  the parameter-sharing SB3 ``VecEnv`` with one slot per AUV of B worlds;
* :mod:`auv_capture_env.rl.buffers`: the rollout buffer and callback that keep
  scrapped-AUV slots out of PPO's losses;
* :mod:`auv_capture_env.rl.sb3_policy`: a saved SB3 model as a
  :class:`~auv_capture_env.policies.base.Policy`;
* :mod:`auv_capture_env.rl.bc`: behaviour cloning into an SB3 policy.

It also registers the prefix ``rllib:`` (``make_policy("rllib:CHECKPOINT")``,
the ``ray`` extra); the RLlib modules import ray and torch and are imported
explicitly too: :mod:`auv_capture_env.rl.rllib_env` (the env as an RLlib
``MultiAgentEnv``) and :mod:`auv_capture_env.rl.rllib_policy` (a checkpoint
as a policy).

:mod:`auv_capture_env.rl.demos` (expert demonstrations, ``.npz``) needs numpy only.
"""

from __future__ import annotations

from typing import Any

from auv_capture_env.policies.base import Policy, register_policy_prefix
from auv_capture_env.rl.gym_envs import register_envs

__all__ = ["register_envs"]


def _load_sb3_policy(path: str, **kwargs: Any) -> Policy:
    """``sb3:PATH``: load a saved Stable-Baselines3 model (unpickles: trusted files only)."""
    from auv_capture_env.rl.sb3_policy import SB3Policy  # torch is imported here, on first use

    return SB3Policy(path, **kwargs)


def _load_rllib_policy(path: str, **kwargs: Any) -> Policy:
    """``rllib:CHECKPOINT``: load an RLlib checkpoint's modules (unpickles: trusted files only)."""
    from auv_capture_env.rl.rllib_policy import RLlibPolicy  # ray and torch are imported here, on first use

    return RLlibPolicy(path, **kwargs)


register_envs()
register_policy_prefix(
    "sb3",
    _load_sb3_policy,
    "a saved Stable-Baselines3 model, sb3:PATH.zip (needs the rl extra; loading unpickles: trusted files only)",
)
register_policy_prefix(
    "rllib",
    _load_rllib_policy,
    "an RLlib checkpoint folder, rllib:DIR (needs the ray extra; loading unpickles: trusted files only)",
)
