"""World state as dataclasses of numpy arrays, batch-first.

Shape legend: ``B`` worlds, ``N`` AUVs, ``K`` capture points, ``M`` static
obstacles, ``O`` moving obstacles. Positions keep x and y in separate arrays:
the pairwise tests (AUVs x obstacles) then run on contiguous ``(B, N, M)``
blocks instead of reducing over a trailing axis of length 2.

The step functions update these arrays in place; :meth:`WorldState.copy`
gives an independent snapshot.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields

import numpy as np

__all__ = [
    "AUVState",
    "CaptureState",
    "MovingObstacleState",
    "StaticObstacleState",
    "TargetState",
    "WorldState",
]

# Collision kinds, stored as int8 codes in ``AUVState.collision``.
NO_COLLISION = 0
COLLISION_STATIC = 1
COLLISION_MOVING = 2
COLLISION_AUV = 3
COLLISION_BOUNDARY = 4
COLLISION_KINDS = ("none", "static_obstacle", "moving_obstacle", "auv", "boundary")


class _ArrayState:
    def copy(self):
        """Deep copy of every array."""
        return copy.deepcopy(self)

    @property
    def batch_size(self) -> int:
        """Number of worlds B."""
        return int(getattr(self, fields(self)[0].name).shape[0])  # type: ignore[arg-type]

    @property
    def nbytes(self) -> int:
        """Bytes of every array held (recursively)."""
        total = 0
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, _ArrayState):
                total += value.nbytes
            elif isinstance(value, dict):
                total += sum(int(v.nbytes) for v in value.values())
            else:
                total += int(value.nbytes)
        return total

    def put_rows(self, rows: np.ndarray, other: _ArrayState) -> None:
        """Overwrite worlds ``rows`` in place with the worlds of ``other`` (a state of ``len(rows)`` worlds).

        Arrays keep their identity; only the given rows are written.
        """
        for f in fields(self):  # type: ignore[arg-type]
            mine, theirs = getattr(self, f.name), getattr(other, f.name)
            if isinstance(mine, _ArrayState):
                mine.put_rows(rows, theirs)
            elif isinstance(mine, dict):
                for key, value in mine.items():
                    value[rows] = theirs[key]
            else:
                mine[rows] = theirs


@dataclass
class AUVState(_ArrayState):
    """The vehicles."""

    x: np.ndarray  # (B, N) float64 position
    y: np.ndarray  # (B, N)
    heading: np.ndarray  # (B, N) [rad], wrapped to [-pi, pi)
    speed: np.ndarray  # (B, N) water-relative speed
    ground_vx: np.ndarray  # (B, N) ground velocity of the last step
    ground_vy: np.ndarray  # (B, N)
    alive: np.ndarray  # (B, N) bool, False once scrapped
    collision: np.ndarray  # (B, N) int8 collision kind code, 0 while alive
    energy: np.ndarray  # (B, N) sum of speed^3 * dt (propulsion against the water)
    distance: np.ndarray  # (B, N) ground distance travelled
    turns: np.ndarray  # (B, N) int64 turns: runs of same-direction steps turning more than the threshold
    turns_by_threshold: np.ndarray  # (B, N, T) int64 the same at each of step.TURN_SENSITIVITY_DEG
    turn_sign: np.ndarray  # (B, N, 1 + T) int8 -1/0/+1 last step's turn per threshold (0: below it)
    speed_jumps: np.ndarray  # (B, N) int64 steps whose speed changed by more than speed_jump_threshold
    min_clearance: np.ndarray  # (B, N) smallest surface gap to an obstacle seen at a step's start (inf: none)


@dataclass
class TargetState(_ArrayState):
    """The target."""

    x: np.ndarray  # (B,)
    y: np.ndarray  # (B,)
    heading: np.ndarray  # (B,) direction of motion [rad]
    vx: np.ndarray  # (B,) velocity of the last step
    vy: np.ndarray  # (B,)
    distance: np.ndarray  # (B,) ground distance travelled (its path length)


@dataclass
class StaticObstacleState(_ArrayState):
    """Static circles."""

    x: np.ndarray  # (B, M)
    y: np.ndarray  # (B, M)
    radius: np.ndarray  # (B, M)


@dataclass
class MovingObstacleState(_ArrayState):
    """Moving circles and the parameters of their motion forms.

    The auxiliary arrays mean different things per form (see
    :mod:`auv_capture_env.core.obstacles`); unused entries are zero.
    """

    x: np.ndarray  # (B, O)
    y: np.ndarray  # (B, O)
    vx: np.ndarray  # (B, O) velocity of the last step
    vy: np.ndarray  # (B, O)
    radius: np.ndarray  # (B, O)
    speed: np.ndarray  # (B, O)
    heading: np.ndarray  # (B, O) linear / random walk: direction of motion
    anchor_x: np.ndarray  # (B, O) orbit centre, or patrol start
    anchor_y: np.ndarray  # (B, O)
    end_x: np.ndarray  # (B, O) patrol end
    end_y: np.ndarray  # (B, O)
    phase: np.ndarray  # (B, O) orbit angle [rad], or patrol fraction in [0, 1]
    direction: np.ndarray  # (B, O) +1 / -1: orbit sense, or patrol direction
    orbit_radius: np.ndarray  # (B, O)


@dataclass
class CaptureState(_ArrayState):
    """Capture points and which AUV holds which."""

    x: np.ndarray  # (B, K)
    y: np.ndarray  # (B, K)
    assignment: np.ndarray  # (B, N) int64 point index of each AUV, -1 for none
    occupied: np.ndarray  # (B, K) bool
    auv_occupies: np.ndarray  # (B, N) bool, AUV holds its assigned point
    distance: np.ndarray  # (B, N) distance of each AUV to its assigned point, 0 for none
    held_steps: np.ndarray  # (B, K) int64 steps at whose end each point was occupied
    first_held: np.ndarray  # (B, K) int64 first step at whose end each point was occupied, -1 never


@dataclass
class WorldState(_ArrayState):
    """Everything that evolves in B worlds."""

    t: np.ndarray  # (B,) int64 steps taken
    auvs: AUVState
    target: TargetState
    static_obstacles: StaticObstacleState
    moving_obstacles: MovingObstacleState
    capture: CaptureState
    current_field: dict[str, np.ndarray]  # per-world parameters drawn by the current model
