"""Typed, frozen configuration of one world.

Every section is a frozen dataclass whose defaults follow the paper's Table 1
where the paper gives a value (``R = 10``, ``D_min = 3``, the S-angle
``pi/4``); the rest are chosen defaults, documented at the field.

Each dataclass checks its fields when it is built, however it is built: the
types by hint (:func:`~auv_capture_env.core.coerce.check_types`) and the
ranges, raising a :class:`ConfigError` naming the dotted key. Configs are
built from plain mappings (keyword arguments, YAML) with
:func:`~auv_capture_env.core.config.config_from_dict`, which also rejects
unknown keys and checks the layout.

Units: lengths in the paper's workspace units, speeds in units per step
(``dt = 1`` is one waypoint iteration of the paper), angles in radians.

Bounds by physics, not by sign: every length, speed, period and circulation
lies in a closed range (:data:`LENGTH`, :data:`SPEED`, :data:`PERIOD`,
:data:`CIRCULATION` and their ``_OR_ZERO`` twins). The floors keep every
quotient of the step and of the observation (a heading change
``speed dt / turn_radius``, a vortex ``circulation / core_radius``, an
observed ``current / max_speed``) finite; the ceilings keep the largest of
those quotients, a floor divided into a ceiling, well inside float32, so
that every declared observation bound is finite. Both are far outside any
meaningful world (the paper's workspace is 300 units, its speeds 1-14 units
per step): they refuse only values that would make NaN or infinite bounds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from typing import Any, Literal

from auv_capture_env.core.coerce import Bound, ConfigError
from auv_capture_env.core.coerce import check_types as _check_types
from auv_capture_env.core.coerce import require as _require
from auv_capture_env.core.coerce import require_range as _within_range
from auv_capture_env.core.coerce import require_within as _within

__all__ = [
    "ANGLE",
    "CIRCULATION",
    "LENGTH",
    "LENGTH_OR_ZERO",
    "PERIOD",
    "SPEED",
    "SPEED_OR_ZERO",
    "AUVParams",
    "CaptureParams",
    "ConfigError",
    "CrossingParams",
    "CurrentParams",
    "EnvConfig",
    "FamilyParams",
    "GridObservationParams",
    "MovingObstacleParams",
    "MovingObstacleSpec",
    "ObservationParams",
    "RewardParams",
    "SensorParams",
    "StaticObstacleParams",
    "TargetParams",
    "WorkspaceParams",
]


def _finite(value: float) -> bool:
    return math.isfinite(value)


LENGTH = Bound(1e-3, 1e7, "units")
"""A positive length: a radius, a range, a workspace side, a cell (chosen floor and ceiling)."""
LENGTH_OR_ZERO = Bound(0.0, 1e7, "units")
"""A length that may be 0 (a clearance, a jitter, a body radius, a noise)."""
SPEED = Bound(1e-3, 1e6, "units/step")
"""A positive speed (the AUVs' top speed, their speed change per step)."""
SPEED_OR_ZERO = Bound(0.0, 1e6, "units/step")
"""A speed that may be 0 (the target, the obstacles, the current)."""
PERIOD = Bound(1e-3, 1e7, "steps")
"""A positive duration: the time step, a gyre period."""
CIRCULATION = Bound(0.0, 1e12, "units^2/step")
"""The circulation of a vortex."""
ANGLE = Bound(1e-3, math.pi, "rad")
"""A positive half-angle of the sonar's field of view."""


MotionForm = Literal["linear", "orbit", "patrol", "random_walk"]
TargetMotion = Literal["static", "constant_velocity", "random_walk", "evasive"]
TargetEvasion = Literal["weighted", "nearest", "centroid", "gap"]
CurrentKind = Literal["none", "uniform", "piecewise", "vortex", "double_gyre"]
AssignmentCost = Literal["euclidean", "similarity"]
ActionMode = Literal["speed_turn", "velocity", "discrete"]


@dataclass(frozen=True)
class WorkspaceParams:
    """The rectangular workspace ``[0, width] x [0, height]``."""

    width: float = 300.0  # paper: 300 x 300
    height: float = 300.0

    def __post_init__(self) -> None:
        _check_types(self)
        _within(self.width, "width", LENGTH)
        _within(self.height, "height", LENGTH)


@dataclass(frozen=True)
class AUVParams:
    """The vehicles.

    Attributes:
        count: Number of AUVs, 1..16 (must be at least ``capture.num_points``).
        max_speed: Largest water-relative speed [units/step].
        turn_radius: Minimum turning radius R; heading may change by at most
            ``speed * dt / turn_radius`` per step (paper: R = 10).
        body_radius: Radius used for collision tests (the paper treats AUVs
            as points; a small positive radius keeps contacts meaningful).
        max_speed_change: Largest change of speed per step, or ``None`` for
            no limit (chosen; the paper does not bound acceleration).
        starts: Start poses ``(x, y, heading)``, one per AUV, or ``None`` for
            the default: AUVs spread over the workspace corners, facing the
            target.
        start_jitter: Uniform jitter added to each start's x and y [units],
            given or default, drawn from the env's generator each episode
            (so that seeds differ even in a hand-placed scenario).
    """

    count: int = 4
    max_speed: float = 5.0
    turn_radius: float = 10.0
    body_radius: float = 0.5
    max_speed_change: float | None = None
    starts: tuple[tuple[float, float, float], ...] | None = None
    start_jitter: float = 0.0

    def __post_init__(self) -> None:
        _check_types(self)
        _require(1 <= self.count <= 16, "count", f"must be in 1..16, got {self.count}")
        _within(self.max_speed, "max_speed", SPEED)
        _within(self.turn_radius, "turn_radius", LENGTH)
        _within(self.body_radius, "body_radius", LENGTH_OR_ZERO)
        if self.max_speed_change is not None:
            _within(self.max_speed_change, "max_speed_change", SPEED)
        _within(self.start_jitter, "start_jitter", LENGTH_OR_ZERO)
        if self.starts is not None:
            _require(
                len(self.starts) == self.count,
                "starts",
                f"needs one (x, y, heading) per AUV: got {len(self.starts)} for count={self.count}",
            )
            for i, pose in enumerate(self.starts):
                _require(all(_finite(v) for v in pose), f"starts[{i}]", "must be finite")


@dataclass(frozen=True)
class TargetParams:
    """The target and its motion model.

    Attributes:
        position: Initial position, or ``None`` to draw it uniformly from the
            central half of the workspace (paper: static at (150, 150)).
        motion: ``static`` | ``constant_velocity`` | ``random_walk`` | ``evasive``.
        speed: Target speed [units/step] for the moving models; the evasive
            target flees at up to this speed.
        heading: Initial heading of a constant-velocity target, or ``None`` to
            draw it from the env's generator.
        turn_std: Standard deviation of the random-walk heading change per
            step [rad].
        flee_radius: The evasive target flees when the nearest live AUV is
            closer than this; otherwise it stays put.
        evasion: How the evasive target picks its flight direction (chosen;
            the paper's target is static; rules in
            :mod:`auv_capture_env.core.target`): ``weighted`` (default, the
            rule since v0: away from the inverse-square-weighted sum of the
            AUVs within ``flee_radius``), ``nearest`` (straight away from the
            nearest live AUV), ``centroid`` (away from the centroid of the
            live AUVs within ``flee_radius``), ``gap`` (the smarter evader:
            toward the middle of the largest angular gap between the bearings
            of all live AUVs). The last three also steer clear of walls and
            static obstacles ahead.
        radius: Body radius used to keep the target out of obstacles.
    """

    position: tuple[float, float] | None = (150.0, 150.0)
    motion: TargetMotion = "static"
    speed: float = 1.0
    heading: float | None = None
    turn_std: float = 0.3
    flee_radius: float = 60.0
    radius: float = 1.0
    evasion: TargetEvasion = "weighted"

    def __post_init__(self) -> None:
        _check_types(self)
        if self.position is not None:
            _require(all(_finite(v) for v in self.position), "position", "must be finite")
        _within(self.speed, "speed", SPEED_OR_ZERO)
        _require(_finite(self.turn_std) and self.turn_std >= 0, "turn_std", "must be >= 0")
        _within(self.flee_radius, "flee_radius", LENGTH)
        _within(self.radius, "radius", LENGTH_OR_ZERO)
        if self.heading is not None:
            _require(_finite(self.heading), "heading", "must be finite")


@dataclass(frozen=True)
class CaptureParams:
    """Capture points around the target and their assignment.

    Attributes:
        num_points: K capture points evenly spaced on a circle (paper: 4).
        radius: Radius r_c of that circle (paper: R = 10).
        angle_offset: Angle of point 0 [rad]; point k sits at
            ``angle_offset + 2 pi k / K``.
        occupy_distance: A point is occupied when its AUV is within this
            distance (paper: D_min = 3).
        assignment_cost: ``euclidean`` (distance AUV-point) or ``similarity``
            (the paper's direction similarity, ``1 - cos`` of the angle at the
            target between the AUV and the point).
        reassign_every_step: Recompute the Hungarian assignment every step
            instead of only at reset and when an assigned AUV is scrapped.
    """

    num_points: int = 4
    radius: float = 10.0
    angle_offset: float = 0.0
    occupy_distance: float = 3.0
    assignment_cost: AssignmentCost = "euclidean"
    reassign_every_step: bool = False

    def __post_init__(self) -> None:
        _check_types(self)
        _require(1 <= self.num_points <= 16, "num_points", f"must be in 1..16, got {self.num_points}")
        _within(self.radius, "radius", LENGTH)
        _require(_finite(self.angle_offset), "angle_offset", "must be finite")
        _within(self.occupy_distance, "occupy_distance", LENGTH)


@dataclass(frozen=True)
class StaticObstacleParams:
    """Static circular obstacles (known beforehand, as in the paper).

    Attributes:
        circles: Explicit obstacles ``(x, y, radius)``; when given, ``count``
            and the random layout are ignored.
        count: Number of obstacles generated from the env's seed.
        radius_range: Radii of generated obstacles, drawn uniformly.
        clearance: Minimum gap between a generated obstacle and any AUV start
            or capture point. Generated obstacles may overlap each other,
            forming the obstacle groups the paper divides into domains.
        ensure_reachable: Redraw a generated layout until every AUV can reach
            the capture points around the static obstacles (checked on an
            occupancy raster; see :func:`auv_capture_env.core.layout.reachable`).
    """

    circles: tuple[tuple[float, float, float], ...] | None = None
    count: int = 20
    radius_range: tuple[float, float] = (4.0, 10.0)
    clearance: float = 8.0
    ensure_reachable: bool = False

    def __post_init__(self) -> None:
        _check_types(self)
        _require(0 <= self.count <= 512, "count", f"must be in 0..512, got {self.count}")
        _within_range(self.radius_range, "radius_range", LENGTH)
        _within(self.clearance, "clearance", LENGTH_OR_ZERO)
        if self.circles is not None:
            _require(len(self.circles) <= 512, "circles", f"at most 512 obstacles, as count, got {len(self.circles)}")
            for i, (x, y, r) in enumerate(self.circles):
                _require(_finite(x) and _finite(y), f"circles[{i}]", "centre must be finite")
                _require(LENGTH.contains(r), f"circles[{i}][2]", f"radius must be in [0.001, 1e+07] units, got {r:g}")

    @property
    def num_obstacles(self) -> int:
        """Number of static obstacles in every world."""
        return len(self.circles) if self.circles is not None else self.count


@dataclass(frozen=True)
class MovingObstacleSpec:
    """One moving obstacle placed by hand (a scenario file's ``moving_obstacles.obstacles`` entry).

    Attributes:
        motion: ``linear`` | ``orbit`` | ``patrol`` | ``random_walk``.
        position: Start position (``linear``, ``random_walk``, ``patrol``) or
            orbit centre (``orbit``).
        speed: Speed [units/step].
        heading: Direction of motion [rad] (``linear``, ``random_walk``).
        end: Far end of a ``patrol`` segment.
        orbit_radius: Radius of an ``orbit``.
        phase: Start angle on an ``orbit`` [rad], or start fraction of a
            ``patrol`` segment in ``[0, 1]``.
        clockwise: Orbit sense, or a patrol that starts moving back toward
            ``position``.
        radius: Radius of the obstacle.
    """

    motion: MotionForm = "linear"
    position: tuple[float, float] = (0.0, 0.0)
    speed: float = 5.0
    heading: float = 0.0
    end: tuple[float, float] | None = None
    orbit_radius: float = 20.0
    phase: float = 0.0
    clockwise: bool = False
    radius: float = 5.0

    def __post_init__(self) -> None:
        _check_types(self)
        _require(all(_finite(v) for v in self.position), "position", "must be finite")
        _within(self.speed, "speed", SPEED_OR_ZERO)
        _require(_finite(self.heading), "heading", "must be finite")
        _within(self.radius, "radius", LENGTH)
        _within(self.orbit_radius, "orbit_radius", LENGTH)
        _require(_finite(self.phase), "phase", "must be finite")
        if self.motion == "patrol":
            _require(self.end is not None, "end", "a patrol obstacle needs an end point")
            _require(0.0 <= self.phase <= 1.0, "phase", "a patrol phase is a fraction in [0, 1]")
        if self.end is not None:
            _require(all(_finite(v) for v in self.end), "end", "must be finite")


@dataclass(frozen=True)
class CrossingParams:
    """Generated moving obstacles aimed across the AUVs' straight legs (the crossing suite; all chosen).

    With ``enabled``, obstacle ``k`` is aimed at AUV ``k mod N``: it patrols a
    straight line through the point ``P`` its AUV would reach along the
    straight line from its start to its capture point at the drawn
    ``contact`` step (at top speed, holding the line with VVS against the
    current met at the start), and passes ``P`` at that step. It closes in on
    the AUV from a bearing drawn in ``bearing_range`` off the AUV's heading,
    on a random side (0: head-on; the sonar's half-angle: from the edge of
    the cone), at a speed drawn from ``moving_obstacles.speed_range``. A
    layout is kept only if an AUV that waits can survive (see
    :func:`auv_capture_env.core.crossing.init_crossing_obstacles`); static
    obstacles keep ``static_obstacles.clearance`` from the straight legs.
    Rejection skews the drawn speeds toward the slow end.

    Attributes:
        enabled: Aim the generated moving obstacles (they must be ``patrol``). Default off.
        contact_steps: Range of the step at which an obstacle reaches its AUV's leg (chosen).
        bearing_range: Range of the bearing [rad] off the heading from which it closes in
            (chosen; 0.6 is about the paper's fast crosser's 34 degrees, inside pi/4).
        half_length: Longest reach of the patrol on either side of ``P`` (chosen).
        wait_lead: The waiting AUV of the solvability check stops this many steps of top
            speed short of the contact point and resumes this many steps after the contact.
        check_margin: Clearance beyond contact the waiting AUV must keep (chosen).
        patrol_length: Range of the whole patrol segment's length (the patrol suite; chosen).
            With it, the segment is laid so that the obstacle turns round ``turn_steps``
            before it reaches ``P`` (the deadly pass starts at a turn-round) and ends the
            drawn length beyond that turn-round, cut at the walls; ``None`` (default): the
            segment reaches ``half_length`` either side of ``P`` (the crossing suite).
        turn_steps: Range of the steps from the turn-round to ``P`` with ``patrol_length`` (chosen).
        slow_speeds: With fractions given, the solvability check is the slowing one: every
            AUV must have one of these fractions of its ground speed at which its straight run
            keeps ``check_margin`` clear of every obstacle under the env's swept-contact rule
            (see :func:`auv_capture_env.core.crossing.init_crossing_obstacles`); empty
            (default): the stop-and-resume check with ``wait_lead``, sampled every quarter step.
    """

    enabled: bool = False
    contact_steps: tuple[float, float] = (8.0, 25.0)
    bearing_range: tuple[float, float] = (0.0, 0.6)
    half_length: float = 100.0
    wait_lead: int = 3
    check_margin: float = 1.0
    patrol_length: tuple[float, float] | None = None
    turn_steps: tuple[float, float] = (1.0, 4.0)
    slow_speeds: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        _check_types(self)
        lo, hi = self.contact_steps
        _require(_finite(lo) and _finite(hi) and 1 <= lo <= hi, "contact_steps", "needs 1 <= low <= high")
        lo, hi = self.bearing_range
        _require(
            _finite(lo) and _finite(hi) and 0 <= lo <= hi < math.pi / 2,
            "bearing_range",
            "needs 0 <= low <= high < pi/2",
        )
        _require(hi <= PERIOD.high, "contact_steps", "needs high <= 1e7")
        _within(self.half_length, "half_length", LENGTH)
        _require(1 <= self.wait_lead <= 1_000_000, "wait_lead", "must be in 1..1000000")
        _within(self.check_margin, "check_margin", LENGTH_OR_ZERO)
        if self.patrol_length is not None:
            lo, hi = self.patrol_length
            _require(_finite(lo) and _finite(hi) and 0 < lo <= hi, "patrol_length", "needs 0 < low <= high")
            _within(lo, "patrol_length", LENGTH)
            _within(hi, "patrol_length", LENGTH)
        lo, hi = self.turn_steps
        _require(_finite(lo) and _finite(hi) and 0 < lo <= hi, "turn_steps", "needs 0 < low <= high")
        _require(hi <= PERIOD.high, "turn_steps", "needs high <= 1e7")
        _require(all(_finite(f) and 0 < f <= 1 for f in self.slow_speeds), "slow_speeds", "fractions must be in (0, 1]")


@dataclass(frozen=True)
class MovingObstacleParams:
    """Moving circular obstacles: placed by hand, or generated from the env's seed.

    Attributes:
        obstacles: Hand-placed obstacles; when given, ``count``, ``motion``
            and the random ranges are ignored.
        count: Number of moving obstacles.
        motion: Motion form of each obstacle: one form for all, or a tuple
            with one form per obstacle. ``linear`` bounces off the walls,
            ``orbit`` circles a centre, ``patrol`` goes back and forth between
            two points, ``random_walk`` wanders and bounces off the walls.
        speed_range: Speeds drawn uniformly [units/step]; may exceed the
            AUVs' (the paper's fast obstacle moves about 14 per step).
        radius: Radius of every moving obstacle.
        orbit_radius_range: Orbit radii for ``orbit`` obstacles.
        patrol_length_range: Segment lengths for ``patrol`` obstacles.
        turn_std: Heading noise of ``random_walk`` obstacles [rad/step].
        clearance: Minimum initial distance from any AUV start and capture
            point (chosen so that no AUV is hit before it can react).
        crossing: Aim the generated obstacles across the AUVs' legs (chosen;
            off by default; see :class:`CrossingParams`).
    """

    obstacles: tuple[MovingObstacleSpec, ...] | None = None
    count: int = 4
    motion: MotionForm | tuple[MotionForm, ...] = "linear"
    speed_range: tuple[float, float] = (3.0, 8.0)
    radius: float = 5.0
    orbit_radius_range: tuple[float, float] = (15.0, 40.0)
    patrol_length_range: tuple[float, float] = (40.0, 120.0)
    turn_std: float = 0.3
    clearance: float = 30.0
    crossing: CrossingParams = field(default_factory=CrossingParams)

    def __post_init__(self) -> None:
        _check_types(self)
        _require(0 <= self.count <= 128, "count", f"must be in 0..128, got {self.count}")
        if self.crossing.enabled and self.obstacles is None:
            _require(
                all(f == "patrol" for f in self.forms),
                "crossing.enabled",
                "crossing obstacles patrol across the legs: set moving_obstacles.motion to patrol",
            )
        if self.obstacles is not None:
            _require(len(self.obstacles) <= 128, "obstacles", "at most 128 moving obstacles")
        elif isinstance(self.motion, tuple):
            _require(
                len(self.motion) == self.count,
                "motion",
                f"needs one form per obstacle: got {len(self.motion)} for count={self.count}",
            )
        _within_range(self.speed_range, "speed_range", SPEED_OR_ZERO)
        _within_range(self.orbit_radius_range, "orbit_radius_range", LENGTH)
        _within_range(self.patrol_length_range, "patrol_length_range", LENGTH_OR_ZERO)
        _within(self.radius, "radius", LENGTH)
        _require(_finite(self.turn_std) and self.turn_std >= 0, "turn_std", "must be >= 0")
        _within(self.clearance, "clearance", LENGTH_OR_ZERO)

    @property
    def num_obstacles(self) -> int:
        """Number of moving obstacles in every world."""
        return len(self.obstacles) if self.obstacles is not None else self.count

    @property
    def forms(self) -> tuple[MotionForm, ...]:
        """The motion form of each obstacle."""
        if self.obstacles is not None:
            return tuple(o.motion for o in self.obstacles)
        if isinstance(self.motion, tuple):
            return self.motion
        return (self.motion,) * self.count


@dataclass(frozen=True)
class CurrentParams:
    """Ocean current model and its parameters.

    Attributes:
        kind: ``none``; ``uniform`` (paper, static case: magnitude 2 at 30
            degrees); ``piecewise`` (amplitude and angle linear between
            breakpoints, held for ``update_interval`` steps: the paper
            updates the current once per 3 waypoint updates); ``vortex`` (a
            sum of Lamb-Oseen vortices at seeded positions, plus the uniform
            part); ``double_gyre`` (the time-periodic double gyre stretched
            over the workspace).
        magnitude: Uniform speed [units/step] (also the background of
            ``vortex``).
        angle: Uniform direction [rad], counter-clockwise from +x.
        times: Breakpoint times of ``piecewise`` [steps].
        magnitudes: Amplitude at each breakpoint of ``piecewise``.
        angles: Angle at each breakpoint of ``piecewise`` [rad].
        update_interval: ``piecewise`` holds its value for this many steps.
        jitter: Per-episode random offset of ``piecewise`` amplitudes (a
            fraction, drawn uniformly in ``[-jitter, jitter]``).
        num_vortices: Number of Lamb-Oseen vortices.
        circulation_range: Absolute circulation of each vortex; the sign is
            drawn at random.
        core_radius: Vortex core radius r_0 in ``1 - exp(-r^2/r_0^2)``.
        gyre_amplitude: Peak speed scale A of the double gyre.
        gyre_epsilon: Oscillation amplitude epsilon of the double gyre.
        gyre_period: Period of the double gyre [steps].
    """

    kind: CurrentKind = "uniform"
    magnitude: float = 2.0
    angle: float = math.pi / 6
    times: tuple[float, ...] = (0.0, 30.0, 60.0, 90.0)
    magnitudes: tuple[float, ...] = (1.0, 2.0, 1.5, 2.5)
    angles: tuple[float, ...] = (0.0, 0.5, 1.0, 0.6)
    update_interval: int = 3
    jitter: float = 0.0
    num_vortices: int = 3
    circulation_range: tuple[float, float] = (200.0, 400.0)
    core_radius: float = 20.0
    gyre_amplitude: float = 2.0
    gyre_epsilon: float = 0.25
    gyre_period: float = 100.0

    def __post_init__(self) -> None:
        _check_types(self)
        _within(self.magnitude, "magnitude", SPEED_OR_ZERO)
        _require(_finite(self.angle), "angle", "must be finite")
        n = len(self.times)
        _require(n >= 1, "times", "needs at least one breakpoint")
        _require(
            len(self.magnitudes) == n and len(self.angles) == n,
            "magnitudes",
            f"times, magnitudes and angles need equal lengths, got {n}, {len(self.magnitudes)}, {len(self.angles)}",
        )
        _require(all(_finite(t) for t in self.times), "times", "must be finite")
        _require(all(b > a for a, b in itertools.pairwise(self.times)), "times", "must be strictly increasing")
        for i, m in enumerate(self.magnitudes):
            _within(m, f"magnitudes[{i}]", SPEED_OR_ZERO)
        _require(all(_finite(a) for a in self.angles), "angles", "must be finite")
        _require(1 <= self.update_interval <= 1_000_000, "update_interval", "must be in 1..1000000")
        _require(_finite(self.jitter) and 0 <= self.jitter < 1, "jitter", "must be in [0, 1)")
        _require(0 <= self.num_vortices <= 64, "num_vortices", "must be in 0..64")
        _within_range(self.circulation_range, "circulation_range", CIRCULATION)
        _within(self.core_radius, "core_radius", LENGTH)
        _within(self.gyre_amplitude, "gyre_amplitude", SPEED_OR_ZERO)
        _require(_finite(self.gyre_epsilon) and 0 <= self.gyre_epsilon <= 1e3, "gyre_epsilon", "must be in [0, 1000]")
        _within(self.gyre_period, "gyre_period", PERIOD)


@dataclass(frozen=True)
class SensorParams:
    """Sonar and current sensor of each AUV.

    Attributes:
        sonar_range: Largest range of the sonar [units] (chosen).
        half_angle: Half-angle of the field of view around the heading (the
            paper's S-angle, pi/4).
        num_beams: Number of sonar beams spread evenly over the field of view.
        range_noise_std: Gaussian noise on each sonar range [units].
        current_noise_std: Gaussian noise on each measured current component.
    """

    sonar_range: float = 60.0
    half_angle: float = math.pi / 4
    num_beams: int = 9
    range_noise_std: float = 0.0
    current_noise_std: float = 0.0

    def __post_init__(self) -> None:
        _check_types(self)
        _within(self.sonar_range, "sonar_range", LENGTH)
        _within(self.half_angle, "half_angle", ANGLE)
        _require(1 <= self.num_beams <= 256, "num_beams", "must be in 1..256")
        _within(self.range_noise_std, "range_noise_std", LENGTH_OR_ZERO)
        _within(self.current_noise_std, "current_noise_std", SPEED_OR_ZERO)


@dataclass(frozen=True)
class GridObservationParams:
    """Optional egocentric raster observation beside the vector (for CNN policies).

    Attributes:
        enabled: Add the grid: observations become ``Dict(vector=Box,
            grid=Box)``.
        size: Cells per side k (odd, so the AUV sits in the centre cell).
        cell_size: Side of one cell [units].
        heading_up: Rotate the grid with the AUV's heading (egocentric),
            instead of keeping it aligned with the world axes.
    """

    enabled: bool = False
    size: int = 11
    cell_size: float = 5.0
    heading_up: bool = True

    def __post_init__(self) -> None:
        _check_types(self)
        _require(3 <= self.size <= 129 and self.size % 2 == 1, "size", f"must be odd, in 3..129, got {self.size}")
        _within(self.cell_size, "cell_size", LENGTH)


@dataclass(frozen=True)
class ObservationParams:
    """Optional fields of the vector observation that carry what the scripted planners know.

    The default observation holds what an AUV measures itself (sonar, current,
    its point, the target, its teammates' positions). The scripted planners
    also know the static obstacle map (known beforehand, as in the paper) and,
    with ``bnwn``'s ``share_sightings``, every moving obstacle a live
    teammate's sonar sees this step. These options put the same knowledge in
    the observation, so a learned policy can be compared with the planners on
    equal information. Both are off by default (the observation is then
    unchanged); they are our addition, not the paper's.

    Attributes:
        nearest_static: K, the number of static obstacles of the known map
            listed by surface distance, nearest first: the field
            ``static_map`` of ``4 K`` values (see
            :mod:`auv_capture_env.env.knowledge`). 0 leaves it out.
        team_sightings: Add the field ``team_sightings``: one slot per moving
            obstacle, filled where any live AUV's sonar field of view covers
            it this step.
    """

    nearest_static: int = 0
    team_sightings: bool = False

    def __post_init__(self) -> None:
        _check_types(self)
        _require(0 <= self.nearest_static <= 64, "nearest_static", f"must be in 0..64, got {self.nearest_static}")


@dataclass(frozen=True)
class RewardParams:
    """Weights of the named reward parts (reward = sum of weight * part).

    Attributes:
        progress: Per step, the decrease of the distance to the assigned
            capture point, divided by ``max_speed`` (about -1..1).
        occupy: Per step while the AUV occupies its point (0 or 1).
        success: Once, to every live AUV, when all points are occupied.
        collision: Once, to the AUV that collides (the part is -1).
        energy: Per step, ``-(speed / max_speed)^3``.
        time: Per step, -1.
    """

    progress: float = 1.0
    occupy: float = 0.1
    success: float = 10.0
    collision: float = 10.0
    energy: float = 0.01
    time: float = 0.01

    def __post_init__(self) -> None:
        _check_types(self)
        for f in dataclasses.fields(self):
            _require(_finite(getattr(self, f.name)), f.name, "must be finite")


@dataclass(frozen=True)
class EnvConfig:
    """The whole configuration of one world and episode.

    Attributes:
        workspace: Size of the workspace.
        auv: The vehicles.
        target: The target and its motion.
        capture: Capture points and assignment.
        static_obstacles: Static obstacles.
        moving_obstacles: Moving obstacles.
        current: Ocean current.
        sensors: Sonar and current sensor.
        grid: Optional raster observation.
        observation: Optional fields of the vector observation (the known map, team sightings).
        rewards: Reward weights.
        max_steps: Episode length limit (truncation) [steps].
        action_mode: ``speed_turn`` (Box(-1, 1, (2,))), ``velocity``
            (Box(-1, 1, (2,)), a water-relative velocity command) or
            ``discrete`` (Discrete(15)).
        dt: Time step; the paper's waypoint iteration is 1.
        turn_threshold_deg: Turn metric: a turn is a run of consecutive
            steps whose heading changes the same way by more than this (so a
            corner flown over several steps counts once; the paper counts
            "turns" without a threshold; 5 degrees is our choice).
        speed_jump_threshold: A step whose water-relative speed changes by
            more than this [units/step] counts as a speed jump (the paper's
            Fig. 19 criterion, without a number; 1.0 = 20% of the default
            max speed is our choice).
    """

    workspace: WorkspaceParams = field(default_factory=WorkspaceParams)
    auv: AUVParams = field(default_factory=AUVParams)
    target: TargetParams = field(default_factory=TargetParams)
    capture: CaptureParams = field(default_factory=CaptureParams)
    static_obstacles: StaticObstacleParams = field(default_factory=StaticObstacleParams)
    moving_obstacles: MovingObstacleParams = field(default_factory=MovingObstacleParams)
    current: CurrentParams = field(default_factory=CurrentParams)
    sensors: SensorParams = field(default_factory=SensorParams)
    grid: GridObservationParams = field(default_factory=GridObservationParams)
    observation: ObservationParams = field(default_factory=ObservationParams)
    rewards: RewardParams = field(default_factory=RewardParams)
    max_steps: int = 200
    action_mode: ActionMode = "speed_turn"
    dt: float = 1.0
    turn_threshold_deg: float = 5.0
    speed_jump_threshold: float = 1.0

    def __post_init__(self) -> None:
        _check_types(self)
        _require(1 <= self.max_steps <= 1_000_000, "max_steps", "must be in 1..1000000")
        _within(self.dt, "dt", PERIOD)
        _require(
            _finite(self.turn_threshold_deg) and 0 <= self.turn_threshold_deg < 180,
            "turn_threshold_deg",
            "must be in [0, 180)",
        )
        _require(
            _finite(self.speed_jump_threshold) and self.speed_jump_threshold >= 0,
            "speed_jump_threshold",
            "must be >= 0",
        )
        _require(
            self.auv.count >= self.capture.num_points,
            "auv.count",
            f"needs at least as many AUVs as capture points ({self.capture.num_points}), got {self.auv.count}",
        )
        # Starts inside the workspace: the layout check's (core.layout.check_layout), for given and default starts.
        w, h = self.workspace.width, self.workspace.height
        if self.target.position is not None:
            x, y = self.target.position
            _require(0 <= x <= w and 0 <= y <= h, "target.position", f"({x}, {y}) is outside the workspace")


def __getattr__(name: str) -> Any:
    """The builders that lived here before they moved to :mod:`~auv_capture_env.core.config` (old imports)."""
    if name in ("config_from_dict", "config_to_dict"):
        from auv_capture_env.core import config  # not at the top: config imports this module

        return getattr(config, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True)
class FamilyParams:
    """What a scenario family draws afresh for every episode (chosen, not from the paper).

    A family (``configs/families/NAME.yaml``, read by
    :mod:`auv_capture_env.scenarios.families`) is a base scenario and these
    ranges; each episode's config is the base with every range given here
    drawn once, uniformly, from that episode's generator. ``None`` keeps the
    base scenario's value. Everything drawn is something the config already
    varies between scenarios, so every layout goes through the same checks
    (solvability with ``static_obstacles.ensure_reachable``) at reset.

    Attributes:
        current_kinds: Current kinds to pick from (``none`` or ``uniform``).
        current_magnitude: Range of the uniform current's magnitude [units/step].
        current_angle: Range of its direction [rad].
        static_count: Range (inclusive) of the number of generated static obstacles.
        static_radius_max: Range of the largest static radius (the smallest is the base's).
        moving_count: Range (inclusive) of the number of moving obstacles.
        moving_motions: Motion forms each moving obstacle's form is drawn from.
        moving_speed_max: Range of the moving obstacles' top speed (the lowest is the base's).
        patrol_length_max: Range of the longest patrol segment (the shortest is the base's).
        start_jitter: Range of the start jitter [units].
        perimeter_starts: Chance that the AUVs start at points drawn along the
            inset border (heading toward the workspace centre) instead of the base's starts.
        max_speed: Range of the AUVs' ``max_speed``.
    """

    current_kinds: tuple[str, ...] | None = None
    current_magnitude: tuple[float, float] | None = None
    current_angle: tuple[float, float] | None = None
    static_count: tuple[int, int] | None = None
    static_radius_max: tuple[float, float] | None = None
    moving_count: tuple[int, int] | None = None
    moving_motions: tuple[MotionForm, ...] | None = None
    moving_speed_max: tuple[float, float] | None = None
    patrol_length_max: tuple[float, float] | None = None
    start_jitter: tuple[float, float] | None = None
    perimeter_starts: float = 0.0
    max_speed: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        _check_types(self)
        for key in (
            "current_magnitude", "current_angle", "static_count", "static_radius_max", "moving_count",
            "moving_speed_max", "patrol_length_max", "start_jitter", "max_speed",
        ):  # fmt: skip
            value = getattr(self, key)
            if value is not None:
                lo, hi = value
                _require(_finite(lo) and _finite(hi) and lo <= hi, key, f"needs low <= high, got {value}")
                _require(key == "current_angle" or lo >= 0, key, f"must be >= 0, got {value}")
        for key in ("static_radius_max", "max_speed"):
            value = getattr(self, key)
            _require(value is None or value[0] > 0, key, f"must be positive, got {value}")
        if self.current_kinds is not None:
            _require(len(self.current_kinds) > 0, "current_kinds", "needs at least one kind")
            for kind in self.current_kinds:
                _require(kind in ("none", "uniform"), "current_kinds", f"kinds are none or uniform, got {kind!r}")
        if self.moving_motions is not None:
            _require(len(self.moving_motions) > 0, "moving_motions", "needs at least one motion form")
        _require(0 <= self.perimeter_starts <= 1, "perimeter_starts", "must be in [0, 1]")
