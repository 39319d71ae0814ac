"""Behaviour cloning from demonstrations into an SB3 actor-critic policy (PPO, A2C).

The policy's action distribution is trained to maximize the log-likelihood
of the expert's actions, ``-mean(log pi(a_expert | s))`` by Adam over
shuffled minibatches, through the policy's own ``evaluate_actions``; the
same network is then fine-tuned by PPO. With ``value_coef > 0`` the value
head is fitted at the same time to the demonstrations' discounted returns,
so that PPO's first updates do not start from an arbitrary critic that
would pull the cloned policy away.

The ``imitation`` library was not used: its release pins
``stable-baselines3~=2.2`` and Gymnasium 0.29, which do not install beside
this project's Gymnasium >= 1.0 and SB3 >= 2.3.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy

from auv_capture_env.rl.demos import Demos

__all__ = ["BCResult", "bc_loss", "behaviour_cloning"]


@dataclass(frozen=True)
class BCResult:
    """What :func:`behaviour_cloning` did.

    Attributes:
        nll_before: Mean negative log-likelihood of the expert actions before training.
        nll_after: The same after training.
        epoch_nll: Mean minibatch negative log-likelihood of each epoch.
        samples: Demonstration samples used.
    """

    nll_before: float
    nll_after: float
    epoch_nll: list[float]
    samples: int


def _tensors(policy: ActorCriticPolicy, observations: np.ndarray, actions: np.ndarray) -> tuple[th.Tensor, th.Tensor]:
    obs = th.as_tensor(np.asarray(observations, dtype=np.float32), device=policy.device)
    act = th.as_tensor(np.asarray(actions), device=policy.device)
    return obs, act


def bc_loss(policy: ActorCriticPolicy, observations: np.ndarray, actions: np.ndarray, batch_size: int = 4096) -> float:
    """Mean negative log-likelihood of ``actions`` under ``policy`` (no gradient)."""
    obs, act = _tensors(policy, observations, actions)
    total = 0.0
    policy.set_training_mode(False)
    with th.no_grad():
        for start in range(0, obs.shape[0], batch_size):
            _, log_prob, _ = policy.evaluate_actions(obs[start : start + batch_size], act[start : start + batch_size])
            total += float(-log_prob.sum())
    return total / max(int(obs.shape[0]), 1)


def behaviour_cloning(
    policy: ActorCriticPolicy,
    demos: Demos,
    *,
    epochs: int = 10,
    batch_size: int = 256,
    learning_rate: float = 1e-3,
    value_coef: float = 0.5,
    gamma: float = 0.99,
    seed: int = 0,
    return_scale: float = 1.0,
) -> BCResult:
    """Fit ``policy`` to the expert actions of ``demos`` (in place).

    Args:
        policy: The SB3 policy (``model.policy`` of PPO or A2C), observation
            and action spaces matching the demonstrations.
        demos: Demonstrations from :func:`~auv_capture_env.rl.demos.load_demos`.
        epochs: Passes over the samples.
        batch_size: Minibatch size.
        learning_rate: Adam step size.
        value_coef: Weight of the value head's squared error against the
            discounted returns-to-go (0 leaves the critic alone).
        gamma: Discount of those returns (use the algorithm's).
        seed: Seed of the minibatch shuffling.
        return_scale: Factor on the returns the value head is fitted to (the
            reward normalization's ``1 / sqrt(var)``, when the critic learns
            normalized rewards).

    Returns:
        The log-likelihood before and after, per epoch.

    Raises:
        ValueError: The demonstrations do not fit the policy's spaces.
    """
    obs_shape = tuple(policy.observation_space.shape or ())
    if demos.observations.shape[1:] != obs_shape:
        raise ValueError(
            f"demonstration observations have shape {demos.observations.shape[1:]}, the policy expects {obs_shape}: "
            "record them on the training scenario"
        )
    obs, act = _tensors(policy, demos.observations, demos.actions)
    target = th.as_tensor(demos.returns_to_go(gamma) * return_scale, dtype=th.float32, device=policy.device)
    before = bc_loss(policy, demos.observations, demos.actions)
    optimizer = th.optim.Adam(policy.parameters(), lr=learning_rate)
    rng = np.random.default_rng(seed)
    n = int(obs.shape[0])
    epoch_nll = []
    policy.set_training_mode(True)
    for _ in range(epochs):
        order = th.as_tensor(rng.permutation(n), device=policy.device)
        losses = []
        for start in range(0, n, batch_size):
            idx = order[start : start + batch_size]
            values, log_prob, _ = policy.evaluate_actions(obs[idx], act[idx])
            nll = -log_prob.mean()
            loss = nll + value_coef * th.mean((values.flatten() - target[idx]) ** 2) if value_coef > 0 else nll
            optimizer.zero_grad()
            loss.backward()
            th.nn.utils.clip_grad_norm_(policy.parameters(), 0.5)
            optimizer.step()
            losses.append(float(nll.detach()))
        epoch_nll.append(float(np.mean(losses)))
    policy.set_training_mode(False)
    return BCResult(before, bc_loss(policy, demos.observations, demos.actions), epoch_nll, n)
