"""Export a Stable-Baselines3 PPO actor to a plain ``.npz`` weight file (needs torch).

The file is read back without torch and without unpickling by
:class:`~auv_capture_env.policies.pretrained.PretrainedPolicy`
(``npz:PATH``, or ``pretrained:NAME`` once it is copied into
``auv_capture_env/pretrained/``); the format is described in
:mod:`auv_capture_env.policies.pretrained`.

What is exported: the actor of an ``ActorCriticPolicy`` (``MlpPolicy``) with
the flatten features extractor: the hidden layers of
``mlp_extractor.policy_net`` and ``action_net``, i.e. the deterministic action
(the Gaussian mean, or the logits for ``discrete``). The critic is left out.
A centralized-critic policy (:mod:`auv_capture_env.rl.mappo`) exports the
same way: its actor reads only the first D observation values, the agent's
own vector. ``VecNormalize`` observation statistics, when given, are stored
and applied by the numpy forward pass, with the variance floor of
:class:`~auv_capture_env.rl.normalize.FlooredVecNormalize` (0 for plain ``VecNormalize``); so is the number of stacked frames
(SB3's ``VecFrameStack`` outside ``VecNormalize``).
"""

from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import FlattenExtractor
from torch import nn

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.env.observations import observation_layout
from auv_capture_env.policies.pretrained import PretrainedWeights, config_fields, save_weights

__all__ = ["export_policy", "git_commit", "weights_from_model"]

_ACTIVATIONS: dict[type[nn.Module], str] = {nn.Tanh: "tanh", nn.ReLU: "relu", nn.Identity: "identity"}


def git_commit(cwd: str | Path | None = None) -> str:
    """``git rev-parse HEAD`` of ``cwd`` (default: this file's checkout), or ``"unknown"`` outside a checkout."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=cwd or Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            check=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() or "unknown"


def weights_from_model(
    model: BaseAlgorithm | ActorCriticPolicy,
    config: EnvConfig,
    *,
    obs_rms: Any = None,
    clip_obs: float = 10.0,
    epsilon: float = 1e-8,
    metadata: dict[str, Any] | None = None,
    frames: int = 1,
    var_floor: float = 0.0,
) -> PretrainedWeights:
    """The actor of ``model`` as :class:`~auv_capture_env.policies.pretrained.PretrainedWeights`.

    Args:
        model: A PPO (or A2C) model, or its policy.
        config: The config it was trained on (its observation layout and action mode are recorded).
        obs_rms: ``VecNormalize.obs_rms`` (a ``RunningMeanStd`` with ``mean`` and ``var``), if normalized.
        clip_obs: ``VecNormalize.clip_obs``.
        epsilon: ``VecNormalize.epsilon``.
        metadata: Provenance stored with the weights (recipe, seed, commit, steps...).
        frames: ``VecFrameStack``'s ``n_stack`` when the model was trained on stacked observations.
        var_floor: The normalizer's variance floor
            (:class:`~auv_capture_env.rl.normalize.FlooredVecNormalize`'s ``var_floor``; 0 for plain ``VecNormalize``).

    Raises:
        ValueError: Not an MLP actor-critic policy with a flatten extractor, or its layers do not
            fit the config's observation size.
    """
    policy = model.policy if isinstance(model, BaseAlgorithm) else model
    if not isinstance(policy, ActorCriticPolicy):
        raise ValueError(f"only actor-critic policies (PPO, A2C) export, not {type(policy).__name__}")
    if not isinstance(policy.features_extractor, FlattenExtractor):
        raise ValueError(f"only the flatten features extractor exports, not {type(policy.features_extractor).__name__}")
    if getattr(policy, "squash_output", False):
        raise ValueError("squashed (tanh) Gaussian outputs are not supported")
    layout = observation_layout(config)
    linears: list[nn.Linear] = []
    activation = "identity"
    for module in policy.mlp_extractor.policy_net:
        if isinstance(module, nn.Linear):
            linears.append(module)
        elif type(module) in _ACTIVATIONS:
            name = _ACTIVATIONS[type(module)]
            if activation not in ("identity", name):
                raise ValueError("layers with different activations are not supported")
            activation = name
        else:
            raise ValueError(f"unsupported layer {type(module).__name__} in the actor")
    if not isinstance(policy.action_net, nn.Linear):
        raise ValueError("the action head must be one linear layer")
    linears.append(policy.action_net)
    ws = [lin.weight.detach().cpu().numpy().astype(np.float32) for lin in linears]
    bs = [lin.bias.detach().cpu().numpy().astype(np.float32) for lin in linears]
    d = layout.size
    if ws[0].shape[1] != d * frames:
        raise ValueError(
            f"the actor reads {ws[0].shape[1]} values, {frames} frame(s) of the config's observation have {d * frames}"
        )
    mean = var = None
    if obs_rms is not None:
        mean = np.asarray(obs_rms.mean, dtype=np.float32)[:d]
        var = np.asarray(obs_rms.var, dtype=np.float32)[:d]
    weights = PretrainedWeights(
        weights=ws,
        biases=bs,
        activation=activation,
        obs_fields=[(f.name, int(f.size)) for f in layout],
        config=config_fields(config),
        obs_mean=mean,
        obs_var=var,
        obs_clip=float(clip_obs),
        obs_epsilon=float(epsilon),
        metadata=dict(metadata or {}),
        frames=int(frames),
        obs_var_floor=float(var_floor),
    )
    weights.validate("export")
    return weights


def export_policy(
    model: BaseAlgorithm | ActorCriticPolicy,
    path: str | Path,
    config: EnvConfig,
    *,
    vec_normalize: Any = None,
    metadata: dict[str, Any] | None = None,
    frames: int = 1,
) -> Path:
    """Write the actor of ``model`` to ``path`` (``.npz``); the path written.

    Args:
        model: A PPO (or A2C) model, or its policy.
        path: The ``.npz`` to write.
        config: The config it was trained on.
        vec_normalize: The ``VecNormalize`` wrapper it was trained under (its observation statistics are
            stored, and the variance floor of a :class:`~auv_capture_env.rl.normalize.FlooredVecNormalize`;
            a plain ``VecNormalize`` is recorded with floor 0, as it normalized).
        metadata: Provenance (recipe, seed, commit, steps...); ``commit`` defaults to :func:`git_commit`.
        frames: ``VecFrameStack``'s ``n_stack``, if the model was trained on stacked observations.
    """
    meta = {"commit": git_commit(), **(metadata or {})}
    if isinstance(model, BaseAlgorithm):
        meta.setdefault("timesteps", int(model.num_timesteps))
    kwargs: dict[str, Any] = {}
    if vec_normalize is not None and getattr(vec_normalize, "norm_obs", False):
        kwargs = {
            "obs_rms": vec_normalize.obs_rms,
            "clip_obs": vec_normalize.clip_obs,
            "epsilon": vec_normalize.epsilon,
            "var_floor": float(getattr(vec_normalize, "var_floor", 0.0)),
        }
    return save_weights(path, weights_from_model(model, config, metadata=meta, frames=frames, **kwargs))
