"""Expert demonstrations: record a policy's episodes and store them as a compressed ``.npz``.

Schema (version 1) of the file written by :func:`save_demos`. Samples are
one per live AUV and step, ordered by episode, then step, then AUV, so they
feed a shared (parameter-sharing) policy directly. ``T`` samples, ``E``
episodes, ``D`` observation values:

=================== ============== ==============================================================
key                 shape, dtype   meaning
=================== ============== ==============================================================
observations        (T, D) f4      the AUV's observation before the step (the env's vector)
actions             (T, 2) f4      the expert's action as the env applied it (clipped to [-1, 1]);
                    or (T,) i8     ``Discrete(15)`` index with ``action_mode: discrete``
rewards             (T,) f4        the AUV's reward of the step
dones               (T,) bool      the AUV's episode ends at this step (terminated or truncated)
truncations         (T,) bool      ... because of the step limit (a subset of ``dones``)
episode             (T,) i4        episode index 0..E-1 (into ``seeds``)
agent               (T,) i4        AUV index
step                (T,) i4        step of the episode (0 = first action)
seeds               (E,) i8        seed of each episode (``reset(seed=...)``)
episode_success     (E,) bool      whether the episode captured the target
episode_return      (E,) f8        sum of every AUV's rewards over the episode
policy              () str         the expert's policy name
scenario            () str         the scenario name or path given (``default`` if none)
config_yaml         () str         the resolved config as YAML (load with ``config_from_dict(yaml.safe_load(...))``)
schema_version      () i8          1
=================== ============== ==============================================================

Only the vector observation is recorded (``grid.enabled`` is refused).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_capture_env.core.config import config_from_dict, config_to_dict
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.policies.base import policy_rng

__all__ = ["SCHEMA_VERSION", "Demos", "collect_demos", "load_demos", "save_demos"]

SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Demos:
    """Recorded expert samples (fields as in the module's schema table)."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    truncations: np.ndarray
    episode: np.ndarray
    agent: np.ndarray
    step: np.ndarray
    seeds: np.ndarray
    episode_success: np.ndarray
    episode_return: np.ndarray
    policy: str
    scenario: str
    config_yaml: str

    @property
    def config(self) -> EnvConfig:
        """The config the demonstrations were recorded on."""
        return config_from_dict(yaml.safe_load(self.config_yaml))

    def __len__(self) -> int:
        return int(self.observations.shape[0])

    def returns_to_go(self, gamma: float) -> np.ndarray:
        """Discounted return from each sample to the end of its AUV's episode ``(T,)`` (no bootstrap)."""
        out = np.zeros(len(self), dtype=np.float64)
        following: dict[tuple[int, int], float] = {}
        for t in range(len(self) - 1, -1, -1):  # samples of one (episode, AUV) are in step order
            key = (int(self.episode[t]), int(self.agent[t]))
            later = 0.0 if self.dones[t] else following.get(key, 0.0)
            out[t] = float(self.rewards[t]) + gamma * later
            following[key] = out[t]
        return out


def collect_demos(
    policy_name: str,
    seeds: Sequence[int],
    *,
    scenario: str | None = None,
    config: EnvConfig | None = None,
    successful_only: bool = False,
    progress: Callable[[int], None] | None = None,
) -> Demos:
    """Run ``policy_name`` on each seed through the parallel env and record every AUV's samples.

    The policy is reset with :func:`~auv_capture_env.policies.base.policy_rng` as in
    :func:`~auv_capture_env.rollout.run_episode`, so the episodes are the
    ones ``auv-capture run`` shows for the same seeds.

    Args:
        policy_name: A name :func:`~auv_capture_env.make_policy` knows.
        seeds: Episode seeds.
        scenario: Scenario name or YAML path (or give ``config``).
        config: The config (not with ``scenario``).
        successful_only: Keep only the episodes that captured the target.
        progress: Called with 1 after each episode.

    Raises:
        ValueError: ``grid.enabled``, or no episode kept.
    """
    from auv_capture_env import auv_capture_v1
    from auv_capture_env.policies.base import make_policy

    env = auv_capture_v1.parallel_env(scenario=scenario, config=config)
    if env.config.grid.enabled:
        raise ValueError("demonstrations record the vector observation only; leave grid.enabled off")
    policy = make_policy(policy_name)
    discrete = env.config.action_mode == "discrete"
    index = {a: i for i, a in enumerate(env.possible_agents)}
    columns: dict[str, list[Any]] = {k: [] for k in ("obs", "act", "rew", "done", "trunc", "ep", "agent", "step")}
    kept_seeds: list[int] = []
    successes: list[bool] = []
    returns: list[float] = []
    try:
        for seed in seeds:
            rows: dict[str, list[Any]] = {k: [] for k in columns}
            observations, _ = env.reset(seed=int(seed))
            policy.reset(env.config, policy_rng(int(seed)))
            observe = getattr(policy, "observe", None)
            if observe is not None:
                observe(observations)
            total, t = 0.0, 0
            while env.agents:
                planned = np.asarray(policy.act(env.team_view())[0])
                acts = planned.astype(np.int64) if discrete else np.clip(planned, -1.0, 1.0).astype(np.float32)
                live = list(env.agents)
                next_obs, rewards, terms, truncs, _ = env.step({a: acts[index[a]] for a in live})
                for a in live:  # at the API edge
                    rows["obs"].append(observations[a])
                    rows["act"].append(acts[index[a]])
                    rows["rew"].append(rewards[a])
                    rows["done"].append(terms[a] or truncs[a])
                    rows["trunc"].append(truncs[a] and not terms[a])
                    rows["agent"].append(index[a])
                    rows["step"].append(t)
                total += sum(rewards.values())
                observations = {**observations, **next_obs}
                if observe is not None and env.agents:
                    observe(next_obs)
                t += 1
            if progress is not None:
                progress(1)
            metrics = env.episode_metrics or {}
            if successful_only and not metrics.get("success", False):
                continue
            rows["ep"] = [len(kept_seeds)] * len(rows["obs"])
            for k, column in columns.items():
                column.extend(rows[k])
            kept_seeds.append(int(seed))
            successes.append(bool(metrics.get("success", False)))
            returns.append(total)
    finally:
        env.close()
    if not kept_seeds:
        raise ValueError(
            f"no episode of {policy_name!r} kept (successful_only={successful_only}) from {len(seeds)} seeds"
        )
    n_obs = env.observation_spec.size
    return Demos(
        observations=np.asarray(columns["obs"], dtype=np.float32).reshape(-1, n_obs),
        actions=np.asarray(columns["act"], dtype=np.int64 if discrete else np.float32),
        rewards=np.asarray(columns["rew"], dtype=np.float32),
        dones=np.asarray(columns["done"], dtype=bool),
        truncations=np.asarray(columns["trunc"], dtype=bool),
        episode=np.asarray(columns["ep"], dtype=np.int32),
        agent=np.asarray(columns["agent"], dtype=np.int32),
        step=np.asarray(columns["step"], dtype=np.int32),
        seeds=np.asarray(kept_seeds, dtype=np.int64),
        episode_success=np.asarray(successes, dtype=bool),
        episode_return=np.asarray(returns, dtype=np.float64),
        policy=policy_name,
        scenario=str(scenario or "default"),
        config_yaml=yaml.safe_dump(config_to_dict(env.config), sort_keys=False),
    )


def save_demos(path: str | Path, demos: Demos) -> Path:
    """Write ``demos`` to a compressed ``.npz`` (schema in the module docstring); the path written."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    arrays = {
        k: getattr(demos, k) for k in Demos.__dataclass_fields__ if k not in ("policy", "scenario", "config_yaml")
    }
    np.savez_compressed(
        out,
        **arrays,
        policy=np.array(demos.policy),
        scenario=np.array(demos.scenario),
        config_yaml=np.array(demos.config_yaml),
        schema_version=np.array(SCHEMA_VERSION),
    )
    return out if out.suffix == ".npz" else out.with_name(out.name + ".npz")


def load_demos(path: str | Path) -> Demos:
    """Read a file written by :func:`save_demos` (no pickles are loaded).

    Raises:
        ValueError: A missing key or another schema version.
    """
    with np.load(path, allow_pickle=False) as data:
        version = int(data["schema_version"]) if "schema_version" in data else None
        if version != SCHEMA_VERSION:
            raise ValueError(f"{path}: demonstration schema version {version}, expected {SCHEMA_VERSION}")
        fields: dict[str, Any] = {}
        for name in Demos.__dataclass_fields__:
            if name not in data:
                raise ValueError(f"{path}: missing key {name!r} of the demonstration schema")
            fields[name] = str(data[name]) if name in ("policy", "scenario", "config_yaml") else data[name]
    return Demos(**fields)
