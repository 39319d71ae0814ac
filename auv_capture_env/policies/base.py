"""The policy protocol and the registry of policies by name.

A policy reads a :class:`~auv_capture_env.core.views.TeamView` (what each AUV
may know, for B worlds) and returns actions in the env's action space for
every AUV at once: ``(B, N, 2)`` float for the Box modes, ``(B, N)`` int for
``discrete``. Entries for scrapped AUVs are ignored by the env.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.views import TeamView

__all__ = ["Policy", "make_policy", "policy_names", "register_policy"]


@runtime_checkable
class Policy(Protocol):
    """What every scripted or learned policy provides."""

    name: str

    def reset(self, config: EnvConfig, rng: np.random.Generator) -> None:
        """Prepare for a new episode of ``config``; ``rng`` is the policy's only source of randomness."""

    def act(self, view: TeamView) -> np.ndarray:
        """Actions of every AUV of every world in the env's action space."""


_REGISTRY: dict[str, tuple[Callable[..., Policy], str]] = {}


def register_policy(name: str, factory: Callable[..., Policy], description: str) -> None:
    """Register ``factory`` under ``name`` (an error if the name is taken)."""
    if name in _REGISTRY:
        raise ValueError(f"policy {name!r} is already registered")
    _REGISTRY[name] = (factory, description)


def policy_names() -> dict[str, str]:
    """Registered policy names and their one-line descriptions."""
    return {name: desc for name, (_, desc) in sorted(_REGISTRY.items())}


def make_policy(name: str, **kwargs: object) -> Policy:
    """Build the policy registered as ``name`` with constructor arguments ``kwargs``."""
    try:
        factory, _ = _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown policy {name!r}; available: {sorted(_REGISTRY)}") from None
    return factory(**kwargs)
