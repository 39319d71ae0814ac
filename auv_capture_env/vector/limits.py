"""The vector env's limits: how many worlds a batch may hold, and the range its episode seeds stay in.

* :func:`check_batch`: at most :data:`MAX_NUM_ENVS` worlds, and at most
  :data:`MAX_BATCH_ELEMENTS` elements of step temporaries over all worlds
  (:func:`elements_per_world`), checked before anything is allocated;
* :func:`episode_seeds`: episode ``k`` of world ``b`` after ``reset(seed=s)``
  is seeded with ``(s + b + k B) mod 2**62``, one past the largest seed
  ``reset`` accepts, so every episode seed replays in ``parallel_env``.
"""

from __future__ import annotations

import numpy as np

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.env.parallel_env import MAX_SEED

__all__ = ["MAX_BATCH_ELEMENTS", "MAX_NUM_ENVS", "check_batch", "elements_per_world", "episode_seeds"]

MAX_NUM_ENVS = 65_536
"""Most worlds in one vector env."""
MAX_BATCH_ELEMENTS = 2**27
"""Most array elements the step's largest temporaries may hold over all worlds (about 1 GB of float64)."""


def elements_per_world(config: EnvConfig) -> int:
    """An upper estimate of the array elements of one world's largest step temporaries.

    The sonar's beams against every obstacle and wall, the grid's cells (each
    against every vortex of a ``vortex`` current) and the contact pairs: the
    terms that grow with the config's counts and the grid's size.
    """
    n = config.auv.count
    m = config.static_obstacles.num_obstacles + config.moving_obstacles.num_obstacles
    sonar = n * config.sensors.num_beams * (m + 4)
    grid = 0
    if config.grid.enabled:
        vortices = config.current.num_vortices if config.current.kind == "vortex" else 0
        grid = n * config.grid.size**2 * (1 + vortices)
    return sonar + grid + n * (n + m)


def check_batch(num_envs: int, config: EnvConfig | None = None) -> None:
    """Refuse a batch above the limits (``config`` ``None``: the count alone), with the limit in the message.

    Raises:
        ValueError: More than :data:`MAX_NUM_ENVS` worlds, or more than
            :data:`MAX_BATCH_ELEMENTS` elements of step temporaries.
    """
    if num_envs > MAX_NUM_ENVS:
        raise ValueError(f"num_envs must be at most {MAX_NUM_ENVS}, got {num_envs}")
    if config is None:
        return
    per_world = elements_per_world(config)
    if num_envs * per_world > MAX_BATCH_ELEMENTS:
        raise ValueError(
            f"num_envs={num_envs} with this config needs about {num_envs * per_world:.3g} array elements a step, "
            f"more than the {MAX_BATCH_ELEMENTS:.3g} allowed: use at most {MAX_BATCH_ELEMENTS // per_world} worlds"
        )


def episode_seeds(base: int, rows: np.ndarray, episode: np.ndarray, num_envs: int) -> np.ndarray:
    """``(base + b + k B) mod 2**62`` for worlds ``rows`` in their episodes ``episode[rows]``.

    Both terms of the last sum are below ``2**62``, so it cannot overflow int64.
    """
    span = MAX_SEED + 1
    offset = (rows + episode[rows] * num_envs) % span
    return (base + offset) % span
