"""An RLlib checkpoint as a :class:`~auv_capture_env.policies.base.Policy` (``rllib:CHECKPOINT``).

``make_policy("rllib:runs/ppo_random_easy_seed0/final")``, ``auv-capture run
--policy rllib:DIR`` and ``auv-capture compare --policies bnwn,rllib:DIR``
load the RL modules of a checkpoint written by ``baselines/train_rllib.py``
(any RLlib PPO checkpoint of the new API stack on this env) and run them like
any scripted policy, on the same seeds and with the same metrics.

**Trusted files only**: RLlib checkpoints are partly pickles, which can run
arbitrary code when loaded.

``CHECKPOINT`` is an algorithm checkpoint folder (the one holding
``learner_group/``) or its ``learner_group/learner/rl_module`` folder. The
modules are matched to AUVs by name: one module drives every AUV (parameter
sharing, ``train_rllib.py``'s default ``shared``); otherwise there must be
one module per AUV named after it (``auv_0``, ``auv_1``, ...:
``--policy-per-agent``).

Like the sb3 policy, this one reads the env's observation vectors, handed
over by :func:`~auv_capture_env.rollout.run_episode` through
:meth:`RLlibPolicy.observe`. Actions are deterministic: the action
distribution's mode (the Gaussian mean clipped to ``[-1, 1]``, as RLlib's own
action clipping does for these ``Box(-1, 1)`` spaces, or the arg-max for
``discrete``). Only the vector observation is supported.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModule

from auv_capture_env.core.agents import agent_names
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.env.observations import observation_layout
from auv_capture_env.rl.observing import ObservingPolicy

__all__ = ["RLlibPolicy", "evaluate_modules", "load_modules"]

_MODULE_PATH = ("learner_group", "learner", "rl_module")


def load_modules(checkpoint: str | Path) -> MultiRLModule:
    """The RL modules of an RLlib checkpoint (trusted files only: it unpickles).

    Args:
        checkpoint: An algorithm checkpoint folder, or its ``learner_group/learner/rl_module``.

    Raises:
        FileNotFoundError: No such folder, or no RL modules in it.
        ValueError: The folder is not an RLlib checkpoint.
    """
    folder = Path(checkpoint).resolve()  # RLlib reads through pyarrow, which wants absolute paths
    if not folder.is_dir():
        raise FileNotFoundError(f"no RLlib checkpoint folder {str(checkpoint)!r}")
    if folder.joinpath(*_MODULE_PATH).is_dir():
        folder = folder.joinpath(*_MODULE_PATH)
    if not (folder / "class_and_ctor_args.pkl").is_file():
        raise FileNotFoundError(f"{checkpoint} holds no RLlib modules (no {'/'.join(_MODULE_PATH)} in it)")
    try:
        modules = MultiRLModule.from_checkpoint(folder)
    except Exception as exc:  # unpickling and state errors of a folder that is not a checkpoint
        raise ValueError(f"{checkpoint} is not an RLlib checkpoint: {exc}") from None
    if not isinstance(modules, MultiRLModule):
        raise ValueError(f"{checkpoint} holds a {type(modules).__name__}, not RLlib's multi-agent modules")
    return modules


class RLlibPolicy(ObservingPolicy):
    """Acts with RLlib modules on the env's observations.

    Args:
        modules: Loaded modules (``algo.env_runner.module`` or :func:`load_modules`'
            result), or the path of a checkpoint (trusted files only).
        name: The policy's name in records; default ``rllib:PATH`` or ``rllib``.
    """

    def __init__(self, modules: MultiRLModule | str | Path, name: str | None = None) -> None:
        if isinstance(modules, (str, Path)):
            self.name = name or f"rllib:{modules}"
            modules = load_modules(modules)
        else:
            self.name = name or "rllib"
        self.modules = modules
        self._config: EnvConfig | None = None
        self._obs: np.ndarray | None = None
        self._module_of: list[str] = []

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:  # noqa: ARG002 - deterministic actions
        """Match the modules to the AUVs of ``config``, check their spaces, clear the observations.

        Raises:
            ValueError: No module for some AUV, or modules trained on other spaces.
        """
        if config.grid.enabled:
            raise ValueError("rllib policies read the vector observation only; leave grid.enabled off")
        n, d = config.auv.count, observation_layout(config).size
        ids = sorted(self.modules.keys())
        agents = agent_names(n)
        if len(ids) == 1:
            self._module_of = [ids[0]] * n
        elif set(agents) <= set(ids):
            self._module_of = agents
        else:
            raise ValueError(f"{self.name}: modules {ids} are neither one shared module nor one per AUV {agents}")
        for module_id in set(self._module_of):
            space = self.modules[module_id].observation_space
            shape = tuple(getattr(space, "shape", None) or ())
            if shape != (d,):
                raise ValueError(
                    f"{self.name}: module {module_id!r} reads observations of shape {shape}, but this config's "
                    f"are ({d},): was it trained on another config?"
                )
        self._config = config
        self._obs = np.zeros((1, n, d), dtype=np.float32)

    def act(self, view: TeamView) -> np.ndarray:
        """Deterministic actions ``(B, N, 2)`` (or ``(B, N)`` int for ``discrete``) from the observed vectors."""
        obs, config = self._observed(view)
        b, n, _ = obs.shape
        discrete = config.action_mode == "discrete"
        out = np.zeros((b, n), dtype=np.int64) if discrete else np.zeros((b, n, 2), dtype=np.float32)
        for module_id in dict.fromkeys(self._module_of):  # one forward pass per module
            cols = [i for i, m in enumerate(self._module_of) if m == module_id]
            out[:, cols] = self._deterministic(module_id, obs[:, cols]).reshape(out[:, cols].shape)
        return out if discrete else np.clip(out, -1.0, 1.0)

    def _deterministic(self, module_id: str, obs: np.ndarray) -> np.ndarray:
        """The mode of ``module_id``'s action distribution on observations ``(..., D)``."""
        module = self.modules[module_id]
        with torch.no_grad():
            batch = {"obs": torch.from_numpy(np.ascontiguousarray(obs.reshape(-1, obs.shape[-1])))}
            logits = module.forward_inference(batch)["action_dist_inputs"]
            dist = module.get_inference_action_dist_cls().from_logits(logits)
            return np.asarray(dist.to_deterministic().sample())


def evaluate_modules(
    modules: MultiRLModule,
    seeds: Sequence[int],
    *,
    config: EnvConfig,
    name: str = "rllib",
) -> list[dict[str, Any]]:
    """Run ``modules`` on the given seeds with :func:`~auv_capture_env.rollout.run_episode` (the shared metrics).

    Args:
        modules: The RL modules (e.g. a training algorithm's ``algo.env_runner.module``).
        seeds: Episode seeds.
        config: The env config.
        name: Policy name in the results.

    Returns:
        One :func:`~auv_capture_env.rollout.run_episode` result per seed.
    """
    from auv_capture_env.env.parallel_env import AUVCaptureEnv
    from auv_capture_env.rollout import run_episode

    env = AUVCaptureEnv(config=config)
    policy = RLlibPolicy(modules, name=name)
    try:
        return [run_episode(env, policy, seed=int(s)) for s in seeds]
    finally:
        env.close()
