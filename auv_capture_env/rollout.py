"""Run a policy through the env for whole episodes."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.metrics import distance_to_polyline
from auv_capture_env.policies.base import Policy, policy_rng

__all__ = ["run_episode"]


def run_episode(
    env: AUVCaptureEnv,
    policy: Policy,
    seed: int,
    render: bool = False,
    keep_states: bool = False,
    keep_every: int = 1,
) -> dict[str, Any]:
    """One episode of ``policy`` on ``env`` from ``reset(seed=seed)``.

    The policy gets its own generator, :func:`~auv_capture_env.policies.base.policy_rng`, so that its
    randomness never shifts the env's stream: the same seed gives the same
    world for every policy.

    Args:
        env: The parallel env.
        policy: Any :class:`~auv_capture_env.policies.base.Policy`. One with an
            ``observe(observations)`` method gets the env's observation dict
            after the reset and after every step (before its next ``act``).
        seed: Episode seed.
        render: Collect ``env.render()`` frames (needs ``render_mode="rgb_array"``).
            A policy with an ``overlays()`` method has its drawings passed to
            :meth:`~auv_capture_env.env.parallel_env.AUVCaptureEnv.set_render_overlays`
            before each frame.
        keep_states: Also return ``states``, a copy of the world state after
            reset and after every step (for trajectory plots).
        keep_every: Keep the frames and states of every ``keep_every``-th
            step only (and always the last), so that a long episode's history
            stays bounded; 1 keeps them all.

    Returns:
        The env's :attr:`~auv_capture_env.env.parallel_env.AUVCaptureEnv.episode_metrics` plus ``seed``, ``policy``, ``return``
        (sum of every agent's rewards), ``decision_time_ms_mean`` and
        ``decision_time_ms_max`` (wall-clock time of ``policy.act`` per step),
        ``cross_track_mean_per_auv`` and ``cross_track_max_per_auv`` (distance
        to the policy's ``planned_paths()`` at each step, ``None`` for AUVs
        without a plan or policies without the method),
        and, if asked, ``frames`` and ``states``.
    """
    observations, _ = env.reset(seed=seed)
    policy.reset(env.config, policy_rng(seed))
    check_spec = getattr(policy, "check_observation_spec", None)  # a weight file's field names against the env's
    if check_spec is not None:
        check_spec(env.observation_spec)
    observe = getattr(policy, "observe", None)  # policies that read the observation vectors (learned ones)
    if observe is not None:
        observe(observations)
    index = {a: i for i, a in enumerate(env.possible_agents)}
    overlays = getattr(policy, "overlays", None) if render else None
    total = 0.0
    frames: list[Any] = []
    states = [env.world_state.copy()] if keep_states else []
    if render:
        frames.append(_frame(env, overlays))
    decision_s: list[float] = []
    planned = getattr(policy, "planned_paths", None)
    n = len(env.possible_agents)
    deviation: list[list[float]] = [[] for _ in range(n)]
    if isinstance(keep_every, bool) or not isinstance(keep_every, int) or keep_every < 1:
        raise ValueError(f"keep_every must be a positive int, got {keep_every!r}")
    while env.agents:
        view = env.team_view()
        start = time.perf_counter()
        actions = policy.act(view)[0]
        decision_s.append(time.perf_counter() - start)
        if planned is not None:
            _record_deviation(view, planned(), deviation)
        observations, rewards, _, _, _ = env.step({a: actions[index[a]] for a in env.agents})
        if observe is not None and env.agents:
            observe(observations)
        total += sum(rewards.values())
        kept = len(decision_s) % keep_every == 0 or not env.agents  # the step's index, and the last step
        if render and kept:
            frames.append(_frame(env, overlays))
        if keep_states and kept:
            states.append(env.world_state.copy())
    metrics = env.episode_metrics
    assert metrics is not None, "the env ended an episode without episode_metrics"
    out = dict(metrics, seed=seed, policy=policy.name, **{"return": total})
    # Wall-clock time of policy.act per step (for all AUVs of the world together).
    out["decision_time_ms_mean"] = 1e3 * float(np.mean(decision_s)) if decision_s else 0.0
    out["decision_time_ms_max"] = 1e3 * float(np.max(decision_s)) if decision_s else 0.0
    # Cross-track deviation from the policy's own planned path (None without a plan).
    out["cross_track_mean_per_auv"] = [float(np.mean(d)) if d else None for d in deviation]
    out["cross_track_max_per_auv"] = [float(np.max(d)) if d else None for d in deviation]
    if render:
        out["frames"] = frames
    if keep_states:
        out["states"] = states
    return out


def _record_deviation(view: Any, paths: Any, deviation: list[list[float]]) -> None:
    """Append each live AUV's distance to its planned path (world 0) at this step."""
    if not paths:
        return
    for i, path in enumerate(paths[0]):  # per AUV, at the API edge, not in the simulation step
        if path is not None and len(path) and bool(view.alive[0, i]):
            point = np.array([[view.x[0, i], view.y[0, i]]])
            deviation[i].append(float(distance_to_polyline(point, np.asarray(path))[0]))


def _frame(env: AUVCaptureEnv, overlays: Any) -> Any:
    if overlays is not None:
        env.set_render_overlays(overlays())
    return env.render()
