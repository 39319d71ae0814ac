"""The BNWN planner's parameters (:class:`BNWNParams`), validated where they are built.

Paper symbols and Table 1 values are given per field; the rest are our
choices, each documented with what it does (``docs/policies.md`` has the
ablations). :class:`~auv_capture_env.policies.bnwn.policy.BNWNPolicy` takes
a ``BNWNParams`` or the same names as keyword arguments.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from auv_capture_env.core.params import ConfigError
from auv_capture_env.policies.bnwn.dynamic_grid import GridParams
from auv_capture_env.policies.bnwn.subtargets import SubtargetParams

__all__ = ["PAPER_AVOIDANCE", "BNWNParams"]

# Our moving-obstacle extras switched off: the avoidance is the paper's alone (DJ, read as
# ``dj_reading`` says, sets v_b and with it the grid's steps; the centre neuron is offered while DJ
# flags; only the obstacles DJ flags repel, where they were sighted). The ``bnwn-paper`` policy
# and the ``paper`` rows of benchmarks/bnwn_ablation.py.
PAPER_AVOIDANCE: Mapping[str, Any] = MappingProxyType(
    {
        "predict_moving": False,
        "repel_moving": "dangerous",
        "hold_on_threat": False,
        "swept_moving": False,
        "wall_guard": False,
        "reflect_walls": False,
        "share_sightings": False,
        "hold_along_heading": 0.0,  # not an avoidance extra, but ours too: bnwn-paper holds as before
    }
)

_CHOICES = {
    "vvs_mode": ("heading", "exact"),
    "dj_rule": ("paper", "closest_approach"),
    "dj_reading": ("arrival", "literal"),
    "repel_moving": ("all", "dangerous"),
}
_AT_LEAST_ONE = (
    "replan_interval",
    "lookahead",
    "static_lookahead",
    "stall_steps",
    "track_memory",
    "intercept_window",
    "max_wait",
    "pace_ghosts",
)
_NON_NEGATIVE = (
    "hold_along_heading",
    "turn_weight",
    "intercept_horizon",
    "repair_distance",
    "landing_clearance",
    "lead_in",
    "pace_margin",
    "patrol_tolerance",
)
_POSITIVE = ("d_min", "encircle_tighten", "encircle_radius")
_FLOATS = (
    "intercept_horizon",
    "intercept_speed",
    "repair_distance",
    "intercept_near",
    "landing_clearance",
    "hold_along_heading",
    "encircle_tighten",
    "encircle_radius",
    "lead_in",
    "pace_margin",
    "patrol_tolerance",
)


@dataclass(frozen=True)
class BNWNParams:
    """Parameters of the BNWN planner (the paper's method and our additions).

    Attributes:
        e_a: Pheromone of the red node E_a (Table 1: 20).
        e_b: Pheromone of obstacle sources E_b (Table 1: -20).
        d_min: Arrival distance D_min at a red node (Table 1: 3).
        d_max: Reach of local repulsion D_max (Table 1: sqrt(75)).
        step_min: Lower clamp of the steps (Table 1's T1 = 30 is unusable; see dynamic_grid).
        step_max: Upper clamp T2 (Table 1: 30).
        psi1: Axial step learning rate (Table 1: 0.2).
        psi2: Lateral step learning rate (Table 1: 0.1; 0.2 reproduces Table 2).
        e1: Initial axial step E1 (Table 1: 5).
        e2: Initial lateral step E2 (Table 1: 5).
        v_e: Velocity threat boundary (Table 1: 8).
        epsilon1: Zoom of the ellipse for candidates (Table 1: 1).
        s_angle: Sensor half-angle for DJ; ``None`` takes the env's ``sensors.half_angle``
            (Table 1: pi/4).
        beta: ``a_w - c_w = beta tau`` (2 reproduces Table 2).
        mu: Dimension control coefficient of eq. 13 (1: the 3 x 3 neighbourhood).
        fast_lateral_rule: ``"ellipse"`` or ``"table2_fit"`` (see dynamic_grid).
        zeta_high: Hazard coefficient near the line (eq. 1).
        zeta_mid: Hazard coefficient between 2R and 3R.
        zeta_low: Hazard coefficient far from the line.
        epsilon: Discriminant factor of eq. 5.
        k_gain: Effective distance gain K of eq. 5.
        delta_zeta: Retry step of zeta in eq. 5.
        use_vvs: Compensate the current with VVS (False: swim along the plan, drift).
        vvs_mode: ``"heading"`` (eq. 28: swim at the step's speed, heading corrected) or
            ``"exact"`` (land exactly on the waypoint when the top speed allows).
        use_dj: Feed DJ's obstacle speed into the grid (False: v_b = 0 always).
        dj_rule: ``"paper"`` (the algorithm box, with ``dj_reading``) or ``"closest_approach"``
            (ours: predicted closest approach within 10 iterations below ``d_max``).
        dj_reading: How the box's last test is read: ``"arrival"`` (ours, default: the
            obstacle's distance from the crossing when the AUV gets there) or ``"literal"``
            (the nearest track point's distance now; fires about a step before contact).
        repel_moving: ``"all"`` (ours: every moving obstacle in view is an eq. 7 source) or
            ``"dangerous"`` (the paper: only the obstacles DJ flags).
        hold_on_threat: Also offer the centre neuron (wait) when a moving source is predicted
            near some neuron, not only when DJ flags an obstacle (ours).
        predict_moving: Extrapolate moving obstacles (from their tracks) and teammates
            (from heading and speed) over ``lookahead`` steps when scoring neurons.
        swept_moving: Measure the distance to moving sources as the closest approach over each
            step (ours; False: sampled at the step ends and half a step in).
        wall_guard: Offer only neurons from which one of the AUV's turning circles still fits
            inside the walls, once it is in such a pose (ours; False: any neuron inside).
        reflect_walls: Predicted and dead-reckoned obstacles bounce off the walls instead of
            going through them (ours; with ``swept_moving``).
        lookahead: Steps of that extrapolation.
        teammate_lookahead: Steps teammates are extrapolated (at most ``lookahead``).
        static_lookahead: Steps the AUV is carried on along a candidate step when measuring
            its distance to static obstacles.
        moving_margin: Influence radius of a moving obstacle beyond its radius.
        teammate_radius: Influence radius of a live teammate.
        repel_green: Green static obstacles enter eq. 7 too.
        replan_distance: Re-plan when the AUV is this far off its current leg.
        replan_interval: At most one infeasibility re-plan per AUV every this many steps.
        kinematic_approach: Near the capture point, rank neurons by the turn-limited path
            length to it instead of the straight distance (see ``_approach_distance``).
        share_intent: Teammates share their next step; each AUV decides knowing those of the
            teammates before it in agent order (a second scoring pass).
        share_sightings: Every live AUV knows the moving obstacles any teammate's sonar sees
            (ours; False: only its own sightings, and their dead reckoning).
        turn_weight: Pheromone taken off per radian of heading change a neuron asks for
            (0: eq. 15's angle term only as a tie-break).
        stall_steps: Re-plan (around teammates holding their points, too) after this many
            steps without 0.5 of progress toward the red node.
        track_length: Sightings kept per moving obstacle for DJ.
        track_memory: Steps an obstacle out of view is still dead-reckoned from its track
            (at constant speed and turn rate) before its track is dropped.
        intercept: Plan toward where the capture point will be when the AUV can get there
            (constant-velocity prediction from the target's track; ours, see the module
            docstring); no effect on a static target. Off by default (registered as
            ``bnwn-intercept``): on the pursuit scenarios it did not yet beat chasing the
            point where it is (docs/pursuit.md).
        intercept_window: Steps of target track the velocity estimate averages (1: the last
            two sightings).
        intercept_horizon: Longest prediction [steps].
        intercept_speed: Fraction of ``max_speed`` the AUV is assumed to close at (its
            chain is not straight and it turns).
        intercept_near: Within this distance of its capture point the AUV chases the point where
            it is (pure pursuit), so that it comes in from behind, heading the way the point
            moves (a turn-limited AUV cannot turn round on a point it must keep pace with).
        land_ahead: Land on where the point will be after the step instead of where it is.
        landing_clearance: Give up landing on (or holding) the capture point this step when a
            moving obstacle, extrapolated as in the scoring, is predicted to come within this
            distance of the AUV's centre there (measured to the obstacle's surface). Ours; 0:
            never, the AUV holds whatever comes, as before. The grid then chooses, and can dodge
            or wait. Off in ``bnwn``; the ablation variant ``all+landing_clearance`` sets 8 for
            the pursuit scenarios, where the target drags the capture points across the moving
            obstacles' paths (docs/pursuit.md).
        hold_along_heading: Cut the exact landing and hold command to its component along the
            AUV's heading (:func:`~auv_capture_env.policies.vvs.along_heading`) where the current
            at the AUV is slower than this. Ours; 0: never, as before; ``inf``: always; 1.5 (chosen
            between the measurements at 1 and 2 per step, issue 32) in ``bnwn``. Without
            it an AUV holding its point under any current swims its full needed speed along
            whatever heading it arrived with, and facing away from the point it doubles its
            distance every step (issue 32; in still water the needed speed is exactly 0). Cut,
            it stops and drifts, which keeps a point under a weak current; under a strong one
            (2 per step) the drift carries it off its point and into walls, hence the bound.
        repair_distance: With ``intercept``, re-plan the chain only once the predicted point
            is this far from the goal it was planned to; closer, the last node is moved.
        encircle: Approach a ring around the predicted target together and tighten it
            (ours, for an evasive target; applies whenever a point is assigned).
        encircle_tighten: How far inside the team's farthest AUV the ring is drawn.
        encircle_radius: The widest ring (default 70: just outside the flee radius, 60, of the
            shipped evasive scenarios, so that the AUVs that arrive first wait where the target
            does not yet run). The goals are also kept inside the walls.
        lead_in: With ``intercept`` and a moving target, the chain gets a node this far behind
            the predicted point along the target's velocity, so that the AUV arrives heading the
            way the point moves (a turn-limited AUV cannot turn round on a point it must keep
            pace with); 0: none.
        max_wait: With ``intercept`` and a moving target, steps an AUV may wait (the centre
            neuron) before it takes the best other neuron (see ``_stop_waiting``).
        pace: Take only the fraction of the chosen step (from ``pace_fractions``) at which the
            AUV keeps clear of the fitted patrols' back-and-forth and of the forecast obstacles
            over a horizon set by its speed and turning radius (ours; see
            :mod:`~auv_capture_env.policies.bnwn.pace`). False: the whole step, as in the paper.
        pace_fractions: The fractions of the step ``pace`` tries, 1 first, in decreasing order
            (0: hold station against the current).
        pace_margin: Clearance ``pace`` keeps beyond contact.
        pace_ghosts: Phases at which ``pace`` follows a fitted patrol that is out of sight.
        pace_forecast: ``pace`` also keeps clear of the track stage's forecast (constant velocity
            and turn rate over its horizon), not only of the fitted patrols.
        pace_receding: ``pace`` forecasts the return pass only of patrols in sight that are going
            away from the AUV (and of those out of sight); one coming at it is the forecast's.
        pace_patrol_only: ``pace`` slows down only where a fitted patrol's back-and-forth meets
            the whole step (the forecast then only limits how much; default); False: either.
        pace_turnable: ``pace`` takes only a fraction whose water velocity (the step less the
            current) lies within this step's turn of the AUV's heading.
        patrol_needs_turn: ``pace`` takes a track for a patrol only once it has been seen turning
            round on its line (False: any track on a line).
        patrol_tolerance: A track of three or more sightings within this distance of its fitted
            line is taken to be a patrol on that line (``pace``, ``line_forecast``).
        line_forecast: Forecast an obstacle whose track is a patrol line (``patrol_tolerance``)
            straight along its last velocity, without the turn rate of its last three
            sightings, which at a turn-round reads about pi per step (ours; False: the turn
            rate always).
    """

    e_a: float = 20.0
    e_b: float = -20.0
    d_min: float = 3.0
    d_max: float = float(np.sqrt(75.0))
    step_min: float = 1.0
    step_max: float = 30.0
    psi1: float = 0.2
    psi2: float = 0.1
    e1: float = 5.0
    e2: float = 5.0
    v_e: float = 8.0
    epsilon1: float = 1.0
    s_angle: float | None = None
    beta: float = 2.0
    mu: float = 1.0
    fast_lateral_rule: str = "ellipse"
    zeta_high: float = 1.5
    zeta_mid: float = 1.0
    zeta_low: float = 0.5
    epsilon: float = 5.0
    k_gain: float = 5.0
    delta_zeta: float = 0.1
    use_vvs: bool = True
    vvs_mode: str = "heading"
    use_dj: bool = True
    dj_rule: str = "paper"
    dj_reading: str = "arrival"
    repel_moving: str = "all"
    hold_on_threat: bool = True
    predict_moving: bool = True
    swept_moving: bool = True
    wall_guard: bool = True
    reflect_walls: bool = True
    lookahead: int = 3
    static_lookahead: int = 2
    teammate_lookahead: int = 1
    moving_margin: float = 3.0
    teammate_radius: float = 3.0
    repel_green: bool = True
    replan_distance: float = 10.0
    replan_interval: int = 5
    stall_steps: int = 8
    kinematic_approach: bool = True
    share_intent: bool = True
    share_sightings: bool = True
    turn_weight: float = 0.5
    track_length: int = 10
    track_memory: int = 8
    intercept: bool = False
    intercept_window: int = 1
    intercept_horizon: float = 40.0
    intercept_speed: float = 0.9
    intercept_near: float = 40.0
    land_ahead: bool = False
    landing_clearance: float = 0.0
    hold_along_heading: float = 1.5
    repair_distance: float = 10.0
    encircle: bool = False
    encircle_tighten: float = 15.0
    encircle_radius: float = 70.0
    lead_in: float = 0.0
    max_wait: int = 3
    pace: bool = False
    pace_fractions: tuple[float, ...] = (1.0, 0.75, 0.5, 0.25, 0.0)
    pace_margin: float = 2.0
    pace_ghosts: int = 1
    patrol_needs_turn: bool = False
    pace_forecast: bool = True
    pace_receding: bool = True
    pace_patrol_only: bool = True
    pace_turnable: bool = False
    patrol_tolerance: float = 1.5
    line_forecast: bool = False

    def __post_init__(self) -> None:
        for name, allowed in _CHOICES.items():
            value = getattr(self, name)
            if value not in allowed:
                raise ConfigError(name, f"must be one of {allowed}, got {value!r}")
        for name in _AT_LEAST_ONE:
            if getattr(self, name) < 1:
                raise ConfigError(name, f"must be >= 1, got {getattr(self, name)!r}")
        for name in _NON_NEGATIVE:
            if not getattr(self, name) >= 0:
                raise ConfigError(name, f"must be >= 0, got {getattr(self, name)!r}")
        for name in _POSITIVE:
            if not getattr(self, name) > 0:
                raise ConfigError(name, f"must be positive, got {getattr(self, name)!r}")
        if not 1 <= self.teammate_lookahead <= self.lookahead:
            raise ConfigError("teammate_lookahead", f"must be in [1, lookahead], got {self.teammate_lookahead!r}")
        if not 0 < self.intercept_speed <= 1:
            raise ConfigError("intercept_speed", f"must be in (0, 1], got {self.intercept_speed!r}")
        fractions = tuple(float(f) for f in self.pace_fractions)
        if (
            not fractions
            or fractions[0] != 1.0
            or any(not 0.0 <= f <= 1.0 for f in fractions)
            or any(b >= a for a, b in itertools.pairwise(fractions))
        ):
            raise ConfigError(
                "pace_fractions", f"must start at 1 and decrease within [0, 1], got {self.pace_fractions!r}"
            )
        object.__setattr__(self, "pace_fractions", fractions)
        for name in _FLOATS:
            object.__setattr__(self, name, float(getattr(self, name)))
        self.grid()  # GridParams checks the grid's own fields

    @classmethod
    def from_kwargs(cls, base: BNWNParams | None = None, **overrides: Any) -> BNWNParams:
        """``base`` (default: the defaults) with ``overrides``; an unknown name is a clear error."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(overrides) - names)
        if unknown:
            raise TypeError(f"unknown BNWN parameter(s) {unknown}; valid names: {sorted(names)}")
        return cls(**overrides) if base is None else dataclasses.replace(base, **overrides)

    def shared_with(self, other: type) -> dict[str, Any]:
        """The values of the fields that the dataclass ``other`` has too, by name."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(other) if hasattr(self, f.name)}

    def grid(self) -> GridParams:
        """The dynamic grid's parameters (every :class:`GridParams` field is one of ours)."""
        return GridParams(**self.shared_with(GridParams))

    def subtarget_kwargs(self) -> dict[str, Any]:
        """The red-node recursion's hazard coefficients (the rest of ``SubtargetParams`` comes from the env's config)."""
        return self.shared_with(SubtargetParams)
