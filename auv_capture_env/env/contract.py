"""What every face of ``auv_capture_v1`` promises at its edge, written once beside the transition.

:class:`~auv_capture_env.env.transition.Transition` holds the episode rules;
this module holds the rest of the contract that the parallel env
(:class:`~auv_capture_env.env.parallel_env.AUVCaptureEnv`), the vector env
(:class:`~auv_capture_env.vector.vector_env.AUVCaptureVectorEnv`) and the
adapters on them share:

* the config from the constructor arguments (:func:`resolve_config`), the
  layout check included;
* the ``reset`` arguments they accept (:func:`check_reset_arguments`,
  :data:`MAX_SEED`);
* the spaces: one agent's observation (:func:`agent_observation_space`),
  the global state (:func:`state_space`), and either batched to ``(B, N)``
  (:func:`batched_space`);
* what a reset reports of the capture points (:func:`reset_report`).

The action checks and clipping are :class:`~auv_capture_env.env.actions.ActionDecoder`'s,
which the transition builds.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces

from auv_capture_env.core.config import config_from_dict, config_to_dict
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.state import WorldState

if TYPE_CHECKING:
    from auv_capture_env.env.transition import Transition

__all__ = [
    "MAX_SEED",
    "agent_observation_space",
    "batched_space",
    "check_reset_arguments",
    "reset_report",
    "resolve_config",
    "state_space",
]

MAX_SEED = 2**62 - 1
"""Largest ``reset`` seed, in both envs: the vector env's episode seeds ``seed + b + k * B`` stay int64."""


def check_reset_arguments(seed: Any, options: Any) -> None:
    """Refuse a ``reset`` seed that is not an int in ``0..MAX_SEED`` (or None) and options that are not a mapping.

    Raises:
        TypeError: A seed of another type (``bool`` included), or options that are not a mapping.
        ValueError: A negative seed, or one above :data:`MAX_SEED`.
    """
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise TypeError(f"seed must be an int or None, got {type(seed).__name__} {seed!r:.40}")
    if seed is not None and seed < 0:
        raise ValueError(f"seed must be non-negative, got {seed}")
    if seed is not None and seed > MAX_SEED:
        raise ValueError(f"seed must be at most 2**62 - 1 = {MAX_SEED}, got {seed}")
    if options is not None and not isinstance(options, Mapping):
        raise TypeError(f"options must be a dict or None, got {type(options).__name__}")


def resolve_config(
    config: EnvConfig | Mapping[str, Any] | None = None, scenario: str | None = None, **sections: Any
) -> EnvConfig:
    """The env's config from the constructor arguments ``config=``, ``scenario=`` and keyword sections.

    ``max_cycles`` (PettingZoo's name for the episode length) is accepted as an
    alias of ``max_steps``. The layout check (no hand-placed obstacle on a
    start or a capture point, starts inside the workspace) runs whichever way
    the config was built: here for mappings and scenarios, and in
    :class:`~auv_capture_env.core.step.Simulator` for every config.

    Raises:
        ValueError: Both ``scenario`` and ``config`` were given.
        ConfigError: An unknown key, a wrong type or an out-of-range value,
            or ``max_cycles`` and ``max_steps`` with different values.
    """
    if "max_cycles" in sections:
        cycles = sections.pop("max_cycles")
        if "max_steps" in sections and sections["max_steps"] != cycles:
            raise ConfigError(
                "max_cycles",
                f"is an alias of max_steps; got both, with different values ({cycles!r} and {sections['max_steps']!r})",
            )
        sections["max_steps"] = cycles
    if scenario is not None:
        if config is not None:
            raise ValueError("give either scenario= or config=, not both")
        from auv_capture_env.scenarios import load_scenario

        return load_scenario(scenario, **sections)
    if isinstance(config, EnvConfig):
        # A dataclass built by hand has not been through the layout check; the Simulator runs it.
        return config_from_dict(config_to_dict(config), **sections) if sections else config
    return config_from_dict(config, **sections)


def agent_observation_space(transition: Transition) -> spaces.Space:
    """One agent's observation space: the vector's ``Box``, or ``Dict(vector=..., grid=...)`` with the grid."""
    layout = transition.observations.layout
    vector = spaces.Box(layout.low, layout.high, dtype=np.float32)
    grids = transition.grids
    if grids is None:
        return vector
    return spaces.Dict({"vector": vector, "grid": spaces.Box(grids.low, grids.high, dtype=np.float32)})


def state_space(transition: Transition) -> spaces.Box:
    """The global state's ``Box`` (layout ``observations.state_layout``), for centralized critics."""
    layout = transition.observations.state_layout
    return spaces.Box(layout.low, layout.high, dtype=np.float32)


def batched_space(space: spaces.Space, lead: tuple[int, ...]) -> spaces.Space:
    """``space`` for arrays with the leading axes ``lead`` (``(B, N)``).

    A ``Box``'s bounds are broadcast, a ``Dict`` is batched entry by entry
    and a ``Discrete`` becomes a ``MultiDiscrete``.
    """
    if isinstance(space, spaces.Dict):
        return spaces.Dict({key: batched_space(sub, lead) for key, sub in space.spaces.items()})
    if isinstance(space, spaces.Discrete):
        return spaces.MultiDiscrete(np.full(lead, int(space.n)))
    if isinstance(space, spaces.Box):
        shape = (*lead, *space.shape)
        dtype: Any = space.dtype
        return spaces.Box(np.broadcast_to(space.low, shape), np.broadcast_to(space.high, shape), dtype=dtype)
    raise TypeError(f"no batched form of {space}")


def reset_report(world: WorldState, rows: Any = slice(None)) -> dict[str, np.ndarray]:
    """What a reset reports of worlds ``rows``: ``occupied``, ``distance_to_point``, ``assigned_point`` ``(B, N)`` copies."""
    cap = world.capture
    return {
        "occupied": cap.auv_occupies[rows].copy(),
        "distance_to_point": cap.distance[rows].copy(),
        "assigned_point": cap.assignment[rows].copy(),
    }
