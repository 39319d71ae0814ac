"""A Stable-Baselines3 model as a :class:`~auv_capture_env.policies.base.Policy` (``sb3:PATH.zip``).

``make_policy("sb3:model.zip")``, ``auv-capture run --policy sb3:model.zip``
and ``auv-capture compare --policies apf,sb3:model.zip`` load a saved model
with SB3's ``load`` and run it like any scripted policy, on the same seeds and
with the same metrics.

**Trusted files only**: SB3's ``load`` unpickles parts of the file
(cloudpickle), which can run arbitrary code. Load only models you trained
or got from someone you trust.

The model reads the env's observation vectors, not the
:class:`~auv_capture_env.core.views.TeamView` of scripted policies:
:func:`~auv_capture_env.rollout.run_episode` hands them over through
:meth:`SB3Policy.observe` after every reset and step. Two kinds of models
are recognized from their observation space:

* shared (parameter sharing, :class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv`
  or ``AUVCaptureSingle-v0``): observation ``(D,)``, one agent's vector; the
  model acts for every AUV from its own observation;
* centralized (``AUVCapture-v0``): observation ``(N * D,)``, all vectors end
  to end; one prediction gives every AUV's action.

The algorithm (PPO, A2C, SAC, TD3, DQN) is read from the saved policy
class. Actions are deterministic (the mean, or the arg-max). Only the vector
observation is supported, and models trained under ``VecNormalize`` would
need its statistics, which this loader does not apply.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.base_class import BaseAlgorithm

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.env.actions import ActionDecoder
from auv_capture_env.env.observations import observation_layout
from auv_capture_env.rl.observing import ObservingPolicy

__all__ = ["SB3Policy", "evaluate_model", "load_model"]


def load_model(path: str | Path, device: str = "cpu") -> BaseAlgorithm:
    """Load a saved SB3 model, with the algorithm read from the file (trusted files only: it unpickles).

    Args:
        path: The ``.zip`` written by ``model.save`` (the suffix may be left out).
        device: Torch device.

    Raises:
        FileNotFoundError: No such file.
        ValueError: The file is not an SB3 model.
    """
    from stable_baselines3 import A2C, DQN, PPO, SAC, TD3
    from stable_baselines3.common.save_util import load_from_zip_file
    from stable_baselines3.dqn.policies import DQNPolicy
    from stable_baselines3.sac.policies import SACPolicy
    from stable_baselines3.td3.policies import TD3Policy

    file = Path(path)
    if not file.exists() and file.with_suffix(".zip").exists():
        file = file.with_suffix(".zip")
    if not file.is_file():
        raise FileNotFoundError(f"no SB3 model file {str(path)!r}")
    try:
        data, _, _ = load_from_zip_file(file, device=device, load_data=True, print_system_info=False)
    except Exception as exc:  # zipfile, json and unpickling errors of a file that is not a model
        raise ValueError(f"{file} is not a Stable-Baselines3 model: {exc}") from None
    if not data or "policy_class" not in data:
        raise ValueError(f"{file} is not a Stable-Baselines3 model (no policy class in it)")
    policy_class = data["policy_class"]
    algo: type[BaseAlgorithm]
    if issubclass(policy_class, SACPolicy):
        algo = SAC
    elif issubclass(policy_class, TD3Policy):
        algo = TD3
    elif issubclass(policy_class, DQNPolicy):
        algo = DQN
    else:
        algo = PPO if "clip_range" in data else A2C
    return algo.load(file, device=device)


def _model_spaces(config: EnvConfig) -> tuple[int, int, spaces.Space]:
    """``(N, D, single action space)`` of ``config``."""
    return config.auv.count, observation_layout(config).size, ActionDecoder(config).space


class SB3Policy(ObservingPolicy):
    """Acts with an SB3 model on the env's observations.

    Args:
        model: A loaded SB3 model, or the path of a saved one (loaded with
            :func:`load_model`: trusted files only).
        name: The policy's name in records; default ``sb3:PATH`` or ``sb3``.
        device: Torch device used to load a path.
    """

    def __init__(self, model: BaseAlgorithm | str | Path, name: str | None = None, device: str = "cpu") -> None:
        if isinstance(model, (str, Path)):
            self.name = name or f"sb3:{model}"
            model = load_model(model, device=device)
        else:
            self.name = name or "sb3"
        self.model: BaseAlgorithm = model
        self._config: EnvConfig | None = None
        self._centralized = False
        self._obs: np.ndarray | None = None

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic actions
        """Check that the model fits ``config`` (observation and action spaces) and clear the observations.

        Raises:
            ValueError: The model was trained on a config with other spaces.
        """
        if config.grid.enabled:
            raise ValueError("sb3 policies read the vector observation only; leave grid.enabled off")
        n, d, single = _model_spaces(config)
        obs_shape = tuple(self.model.observation_space.shape or ())
        action_space = self.model.action_space
        if obs_shape == (d,):
            self._centralized = False
            expected: spaces.Space = single
        elif obs_shape == (n * d,):
            self._centralized = True
            if isinstance(single, spaces.Discrete):
                expected = spaces.MultiDiscrete([int(single.n)] * n)
            else:
                expected = spaces.Box(-1.0, 1.0, shape=(2 * n,), dtype=np.float32)
        else:
            raise ValueError(
                f"{self.name}: the model's observations have shape {obs_shape}, but this config has "
                f"{n} AUVs of {d} values each (expected ({d},) or ({n * d},)): was it trained on another config?"
            )
        if type(action_space) is not type(expected) or action_space.shape != expected.shape:
            raise ValueError(
                f"{self.name}: the model's action space {action_space} does not fit this config's {expected}"
            )
        self._config = config
        self._obs = np.zeros((1, n, d), dtype=np.float32)

    def act(self, view: TeamView) -> np.ndarray:
        """Deterministic actions ``(B, N, 2)`` (or ``(B, N)`` int for ``discrete``) from the observed vectors."""
        obs, config = self._observed(view)
        b, n, d = obs.shape
        batch = obs.reshape(b, n * d) if self._centralized else obs.reshape(b * n, d)
        actions, _ = self.model.predict(batch, deterministic=True)
        if config.action_mode == "discrete":
            return np.asarray(actions, dtype=np.int64).reshape(b, n)
        return np.clip(np.asarray(actions, dtype=np.float32).reshape(b, n, 2), -1.0, 1.0)


def evaluate_model(
    model: BaseAlgorithm,
    seeds: Sequence[int],
    *,
    scenario: str | None = None,
    config: EnvConfig | None = None,
    name: str = "sb3",
) -> list[dict[str, Any]]:
    """Run ``model`` on the given seeds with :func:`~auv_capture_env.rollout.run_episode` (the shared metrics).

    Args:
        model: A loaded SB3 model.
        seeds: Episode seeds.
        scenario: Scenario name or YAML path (or give ``config``).
        config: The config (not with ``scenario``).
        name: Policy name in the results.

    Returns:
        One :func:`~auv_capture_env.rollout.run_episode` result per seed.
    """
    from auv_capture_env import auv_capture_v1
    from auv_capture_env.rollout import run_episode

    env = auv_capture_v1.parallel_env(scenario=scenario, config=config)
    policy = SB3Policy(model, name=name)
    try:
        return [run_episode(env, policy, seed=int(s)) for s in seeds]
    finally:
        env.close()
