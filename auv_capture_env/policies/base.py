"""The policy protocol and the registry of policies by name.

A policy reads a :class:`~auv_capture_env.core.views.TeamView` (what each AUV
may know, for B worlds) and returns actions in the env's action space for
every AUV at once: ``(B, N, 2)`` float for the Box modes, ``(B, N)`` int for
``discrete``. Entries for scrapped AUVs are ignored by the env.

A policy that reads the env's observation vectors instead (a learned one) may
also define ``observe(observations)``: :func:`~auv_capture_env.rollout.run_episode`
then calls it with the env's per-agent observation dict after ``reset`` and
after every step, before the next ``act``.

Besides names, :func:`make_policy` takes ``PREFIX:ARGUMENT`` for a registered
prefix (:func:`register_policy_prefix`), e.g. ``sb3:model.zip`` for a
Stable-Baselines3 model (registered by :mod:`auv_capture_env.rl`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView

__all__ = [
    "Policy",
    "is_policy_name",
    "make_policy",
    "policy_names",
    "policy_prefixes",
    "policy_rng",
    "register_policy",
    "register_policy_prefix",
]


def policy_rng(seed: int) -> np.random.Generator:
    """The generator a policy gets for the episode of env seed ``seed``: ``default_rng([seed, 1])``.

    Its own stream, apart from the env's (``default_rng(seed)``), so that a
    policy's randomness never shifts the world: the same seed gives the same
    world for every policy. :func:`~auv_capture_env.rollout.run_episode`, the
    demonstrations, the single-AUV Gymnasium env and the benchmarks all use it.
    """
    return np.random.default_rng([int(seed), 1])


@runtime_checkable
class Policy(Protocol):
    """What every scripted or learned policy provides."""

    name: str

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Prepare for a new episode of ``config``; ``rng`` is the policy's only source of randomness."""

    def act(self, view: TeamView) -> np.ndarray:
        """Actions of every AUV of every world in the env's action space."""


_REGISTRY: dict[str, tuple[Callable[..., Policy], str]] = {}
_PREFIXES: dict[str, tuple[Callable[..., Policy], str]] = {}


def register_policy(name: str, factory: Callable[..., Policy], description: str) -> None:
    """Register ``factory`` under ``name`` (an error if the name is taken)."""
    if name in _REGISTRY:
        raise ValueError(f"policy {name!r} is already registered")
    _REGISTRY[name] = (factory, description)


def policy_names() -> dict[str, str]:
    """Registered policy names and their one-line descriptions."""
    return {name: desc for name, (_, desc) in sorted(_REGISTRY.items())}


def register_policy_prefix(prefix: str, factory: Callable[..., Policy], description: str) -> None:
    """Register ``factory`` for names ``PREFIX:ARGUMENT``; it is called as ``factory(ARGUMENT, **kwargs)``."""
    if not prefix or ":" in prefix:
        raise ValueError(f"a policy prefix must be non-empty and without ':', got {prefix!r}")
    if prefix in _PREFIXES:
        raise ValueError(f"policy prefix {prefix!r} is already registered")
    _PREFIXES[prefix] = (factory, description)


def policy_prefixes() -> dict[str, str]:
    """Registered policy prefixes and their one-line descriptions."""
    return {prefix: desc for prefix, (_, desc) in sorted(_PREFIXES.items())}


def is_policy_name(name: str) -> bool:
    """Whether :func:`make_policy` knows ``name``: a registered name or ``PREFIX:ARGUMENT`` of a registered prefix."""
    prefix, sep, argument = name.partition(":")
    return name in _REGISTRY or bool(sep and argument and prefix in _PREFIXES)


def make_policy(name: str, **kwargs: object) -> Policy:
    """Build the policy registered as ``name`` (or ``PREFIX:ARGUMENT``) with constructor arguments ``kwargs``."""
    prefix, sep, argument = name.partition(":")
    if sep and prefix in _PREFIXES:
        if not argument:
            raise ValueError(f"policy {name!r}: nothing after {prefix + ':'!r}")
        return _PREFIXES[prefix][0](argument, **kwargs)
    try:
        factory, _ = _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown policy {name!r}; available: {sorted(_REGISTRY)}") from None
    return factory(**kwargs)
