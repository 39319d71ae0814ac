"""Run a policy through the env for whole episodes."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.policies.base import Policy

__all__ = ["run_episode"]


def run_episode(
    env: AUVCaptureEnv, policy: Policy, seed: int, render: bool = False, keep_states: bool = False
) -> dict[str, Any]:
    """One episode of ``policy`` on ``env`` from ``reset(seed=seed)``.

    The policy gets its own generator, ``default_rng([seed, 1])``, so that its
    randomness never shifts the env's stream: the same seed gives the same
    world for every policy.

    Args:
        env: The parallel env.
        policy: Any :class:`~auv_capture_env.policies.base.Policy`.
        seed: Episode seed.
        render: Collect ``env.render()`` frames (needs ``render_mode="rgb_array"``).
            A policy with an ``overlays()`` method has its drawings passed to
            :meth:`~auv_capture_env.env.parallel_env.AUVCaptureEnv.set_render_overlays`
            before each frame.
        keep_states: Also return ``states``, a copy of the world state after
            reset and after every step (for trajectory plots).

    Returns:
        The env's ``episode_metrics`` plus ``seed``, ``policy``, ``return``
        (sum of every agent's rewards), ``decision_time_ms_mean`` and
        ``decision_time_ms_max`` (wall-clock time of ``policy.act`` per step),
        and, if asked, ``frames`` and ``states``.
    """
    env.reset(seed=seed)
    policy.reset(env.config, np.random.default_rng([seed, 1]))
    index = {a: i for i, a in enumerate(env.possible_agents)}
    overlays = getattr(policy, "overlays", None) if render else None
    total = 0.0
    frames: list[Any] = []
    states = [env.world_state.copy()] if keep_states else []
    metrics: dict[str, Any] | None = None
    if render:
        frames.append(_frame(env, overlays))
    decision_s: list[float] = []
    while env.agents:
        view = env.team_view()
        start = time.perf_counter()
        actions = policy.act(view)[0]
        decision_s.append(time.perf_counter() - start)
        _, rewards, _, _, infos = env.step({a: actions[index[a]] for a in env.agents})
        total += sum(rewards.values())
        if render:
            frames.append(_frame(env, overlays))
        if keep_states:
            states.append(env.world_state.copy())
        for info in infos.values():
            metrics = info.get("episode_metrics", metrics)
    assert metrics is not None, "the env ended an episode without episode_metrics"
    out = dict(metrics, seed=seed, policy=policy.name, **{"return": total})
    # Wall-clock time of policy.act per step (for all AUVs of the world together).
    out["decision_time_ms_mean"] = 1e3 * float(np.mean(decision_s)) if decision_s else 0.0
    out["decision_time_ms_max"] = 1e3 * float(np.max(decision_s)) if decision_s else 0.0
    if render:
        out["frames"] = frames
    if keep_states:
        out["states"] = states
    return out


def _frame(env: AUVCaptureEnv, overlays: Any) -> Any:
    if overlays is not None:
        env.set_render_overlays(overlays())
    return env.render()
