"""One step of B worlds: :class:`Simulator`, with :meth:`Simulator.reset` and :meth:`Simulator.step`.

Order within a step (all worlds, all AUVs and obstacles at once):

1. Current at each AUV's position at the start of the step. The step reads
   only its arguments: the state, the episode's geometry
   (:mod:`~auv_capture_env.core.geometry`), the actions and the random source.
2. Vehicle kinematics (speed and turn limits) -> intended ground displacement.
3. Moving obstacles and the target advance.
4. Swept collision tests of each AUV's segment against static obstacles,
   moving obstacles (relative motion), other AUVs (relative motion; wrecks
   included) and the walls. The earliest contact scraps the AUV, which stays
   at the contact point (:mod:`~auv_capture_env.core.contacts`, or one
   compiled pass, :data:`~auv_capture_env.core.contacts.swept_dense`).
5. Capture points follow the target; assignment is refreshed when asked or
   when an assigned AUV was scrapped; occupancy and mission success.
6. Energy and distance records; time advances.

Moving obstacles are tested along the chord of their step (exact for linear
motion between wall reflections; an orbit's arc deviates from its chord by
``rho (1 - cos(theta / 2))``, under 2 units for the paper's fast obstacle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from auv_capture_env.core import capture as capture_mod
from auv_capture_env.core import contacts, jit
from auv_capture_env.core.collisions import boundary_contact
from auv_capture_env.core.crossing import init_crossing_obstacles, leg_keepout_points
from auv_capture_env.core.currents import current_velocity, init_current_field
from auv_capture_env.core.geometry import EpisodeGeometry, episode_geometry
from auv_capture_env.core.kinematics import propose_motion
from auv_capture_env.core.layout import check_layout, reachable, start_poses
from auv_capture_env.core.obstacles import (
    LayoutError,
    MovingObstacleStepper,
    generate_static_obstacles,
    init_moving_obstacles,
)
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.random import RandomSource, rows_of
from auv_capture_env.core.records import advance_records
from auv_capture_env.core.state import (
    AUVState,
    CaptureState,
    StaticObstacleState,
    WorldState,
)
from auv_capture_env.core.target import advance_target, init_target

__all__ = ["TURN_SENSITIVITY_DEG", "Simulator", "StepEvents", "default_starts"]

# Without the compiled kernels, up to this many (AUV, circle) pairs the swept test runs on every pair (the B = 1
# env); culling pays off above it.
_DENSE_PAIRS = 2048
# Whole layouts a world of the crossing suite draws again when its obstacles find no solvable aim
# (about 1 world in 1,500 of random_crossing needs one).
_LAYOUT_ATTEMPTS = 10
# Turn thresholds [deg] at which turns are also counted, to report the metric's sensitivity.
TURN_SENSITIVITY_DEG = (1.0, 2.0, 5.0, 10.0, 20.0)


@dataclass
class StepEvents:
    """What happened in one step of B worlds."""

    collided: np.ndarray  # (B, N) bool, scrapped in this step
    collision_kind: np.ndarray  # (B, N) int8 kind code of this step's collision, 0 for none
    distance_before: np.ndarray  # (B, N) distance to the assigned point before the step
    distance_after: np.ndarray  # (B, N) distance to the (possibly reassigned) point after it
    auv_occupies: np.ndarray  # (B, N) bool
    point_occupied: np.ndarray  # (B, K) bool
    success: np.ndarray  # (B,) bool, every point occupied at once
    failed: np.ndarray  # (B,) bool, fewer live AUVs than capture points
    heading_trig: tuple[np.ndarray, np.ndarray]  # cos and sin (B, N) of the headings after the step


def default_starts(config: EnvConfig) -> np.ndarray:
    """Start poses ``(N, 3)``; see :func:`auv_capture_env.core.layout.start_poses`."""
    return start_poses(config)


class Simulator:
    """Steps B worlds of one config. Holds only what is derived from the config, never world state.

    Args:
        config: The world configuration. It goes through the layout check
            (:func:`~auv_capture_env.core.layout.check_layout`) here, so a
            dataclass built by hand cannot skip it.

    Raises:
        ConfigError: The layout check failed (naming the key).
    """

    def __init__(self, config: EnvConfig) -> None:
        check_layout(config)
        self.config = config
        self._moving_stepper = MovingObstacleStepper(config.moving_obstacles, config.workspace)
        n = config.auv.count
        self._pair_reach = contacts.pair_reach(n, config.auv.body_radius)
        m, o = config.static_obstacles.num_obstacles, config.moving_obstacles.num_obstacles
        self._column_kind = contacts.column_kinds(m, o, n)
        self._default_starts = default_starts(config)
        self._turn_thresholds = np.radians(np.asarray([config.turn_threshold_deg, *TURN_SENSITIVITY_DEG]))
        self._num_obstacle_columns = config.static_obstacles.num_obstacles + config.moving_obstacles.num_obstacles
        self._cull_margin = contacts.cull_margin(config.workspace.width, config.workspace.height)
        self._flat = np.zeros(0, dtype=np.int64)

    # ------------------------------------------------------------------ reset
    def reset(self, rng: RandomSource, batch_size: int = 1) -> WorldState:
        """Initial state of ``batch_size`` worlds, everything random drawn from ``rng``.

        A world of the crossing suite whose obstacles cannot be aimed solvably
        (see :func:`~auv_capture_env.core.crossing.init_crossing_obstacles`)
        draws its whole layout again from its own stream, after the other
        worlds' draws, so the worlds that succeed at once are the same as
        without the redraw.

        Raises:
            LayoutError: A layout was not found within the generators' rounds
                (for the crossing suite: after ``_LAYOUT_ATTEMPTS`` whole layouts).
        """
        state, unsolved = self._draw_worlds(rng, batch_size)
        for _ in range(_LAYOUT_ATTEMPTS):
            if not unsolved.any():
                break
            rows = np.flatnonzero(unsolved)
            again, unsolved[rows] = self._draw_worlds(rows_of(rng, rows), rows.size)
            state.put_rows(rows, again)
        if unsolved.any():
            raise LayoutError(
                f"could not aim {self.config.moving_obstacles.count} crossing obstacles solvably in "
                f"{int(unsolved.sum())} world(s) after {_LAYOUT_ATTEMPTS + 1} layouts: widen "
                "moving_obstacles.crossing.contact_steps or bearing_range, or lower moving_obstacles.speed_range"
            )
        return state

    def _draw_worlds(self, rng: RandomSource, batch_size: int) -> tuple[WorldState, np.ndarray]:
        """``batch_size`` initial worlds, and ``(B,)`` bool: those whose crossing obstacles found no solvable aim."""
        cfg = self.config
        b, n = batch_size, cfg.auv.count
        starts = np.empty((b, n, 3))  # given or default poses
        starts[:] = self._default_starts
        if cfg.auv.start_jitter > 0:
            starts[..., :2] += rng.uniform(-cfg.auv.start_jitter, cfg.auv.start_jitter, size=(b, n, 2))
            margin = cfg.auv.body_radius + 1e-6
            starts[..., 0] = np.clip(starts[..., 0], margin, cfg.workspace.width - margin)
            starts[..., 1] = np.clip(starts[..., 1], margin, cfg.workspace.height - margin)
        target = init_target(cfg.target, cfg.workspace, rng, b)
        px, py = capture_mod.capture_points(target.x, target.y, cfg.capture)
        keep_x = np.concatenate([starts[..., 0], px, target.x[:, None]], axis=1)
        keep_y = np.concatenate([starts[..., 1], py, target.y[:, None]], axis=1)
        crossing = cfg.moving_obstacles.crossing.enabled and cfg.moving_obstacles.obstacles is None
        static_keep_x, static_keep_y = keep_x, keep_y
        if crossing:
            # The crossing suite aims obstacles at the straight legs: keep those clear of static ones.
            cost0 = capture_mod.assignment_cost(
                starts[..., 0], starts[..., 1], px, py, target.x, target.y, cfg.capture.assignment_cost
            )
            legs = (starts, px, py, capture_mod.assign_points(cost0, np.ones((b, n), dtype=bool)))
            leg_x, leg_y = leg_keepout_points(cfg, *legs)
            static_keep_x = np.concatenate([keep_x, leg_x], axis=1)
            static_keep_y = np.concatenate([keep_y, leg_y], axis=1)
        static = generate_static_obstacles(cfg.static_obstacles, cfg.workspace, static_keep_x, static_keep_y, rng)
        if cfg.static_obstacles.ensure_reachable and cfg.static_obstacles.circles is None:
            self._redraw_unreachable(static, starts, px, py, static_keep_x, static_keep_y, rng)
        if crossing:
            # Aimed with the current each AUV meets at its start (drawn first here, after the
            # obstacles otherwise, so that the other scenarios keep their streams).
            current_field = init_current_field(cfg.current, cfg.workspace, rng, b)
            start_current = current_velocity(
                cfg.current, cfg.workspace, current_field, starts[..., 0], starts[..., 1], np.zeros(b, dtype=np.int64)
            )
            moving, unsolved = init_crossing_obstacles(cfg, *legs, rng, current=start_current)
        else:
            moving = init_moving_obstacles(cfg.moving_obstacles, cfg.workspace, keep_x, keep_y, rng)
            unsolved = np.zeros(b, dtype=bool)
            current_field = init_current_field(cfg.current, cfg.workspace, rng, b)
        zeros = np.zeros((b, n))
        auvs = AUVState(
            x=starts[..., 0].copy(),
            y=starts[..., 1].copy(),
            heading=starts[..., 2].copy(),
            speed=zeros.copy(),
            ground_vx=zeros.copy(),
            ground_vy=zeros.copy(),
            alive=np.ones((b, n), dtype=bool),
            collision=np.zeros((b, n), dtype=np.int8),
            energy=zeros.copy(),
            distance=zeros.copy(),
            turns=np.zeros((b, n), dtype=np.int64),
            turns_by_threshold=np.zeros((b, n, len(TURN_SENSITIVITY_DEG)), dtype=np.int64),
            turn_sign=np.zeros((b, n, 1 + len(TURN_SENSITIVITY_DEG)), dtype=np.int8),
            speed_jumps=np.zeros((b, n), dtype=np.int64),
            min_clearance=np.full((b, n), np.inf),
        )
        cost = capture_mod.assignment_cost(auvs.x, auvs.y, px, py, target.x, target.y, cfg.capture.assignment_cost)
        assignment = capture_mod.assign_points(cost, auvs.alive)
        occupied, auv_occupies, distance = capture_mod.occupancy(
            auvs.x, auvs.y, auvs.alive, assignment, px, py, cfg.capture.occupy_distance
        )
        return WorldState(
            t=np.zeros(b, dtype=np.int64),
            auvs=auvs,
            target=target,
            static_obstacles=static,
            moving_obstacles=moving,
            capture=CaptureState(
                x=px,
                y=py,
                assignment=assignment,
                occupied=occupied,
                auv_occupies=auv_occupies,
                distance=distance,
                held_steps=np.zeros(occupied.shape, dtype=np.int64),
                first_held=np.where(occupied, 0, -1).astype(np.int64),
            ),
            current_field=current_field,
        ), unsolved

    # ------------------------------------------------------------------- step
    def current_at(self, state: WorldState, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Current velocity ``(B, P)`` at points ``(B, P)`` at the state's time."""
        cfg = self.config
        return current_velocity(cfg.current, cfg.workspace, state.current_field, x, y, state.t)

    def step(
        self,
        state: WorldState,
        speed_fraction: np.ndarray,
        turn_fraction: np.ndarray,
        rng: RandomSource,
        geometry: EpisodeGeometry | None = None,
    ) -> StepEvents:
        """Advance every world by one step, updating ``state`` in place.

        The step reads nothing but its arguments and the config: the same
        state, geometry, actions and random stream give the same step.

        Args:
            state: World state of B worlds.
            speed_fraction: ``(B, N)`` in ``[0, 1]``.
            turn_fraction: ``(B, N)`` in ``[-1, 1]``.
            rng: The env's generator.
            geometry: The worlds' :func:`~auv_capture_env.core.geometry.episode_geometry`,
                built at their reset; ``None`` builds it from ``state`` for this call.

        Returns:
            The step's events.
        """
        cfg = self.config
        dt = cfg.dt
        auvs, cap = state.auvs, state.capture
        alive0 = auvs.alive
        distance_before = cap.distance

        if geometry is None:
            geometry = episode_geometry(cfg, state)
        cu, cv = self.current_at(state, auvs.x, auvs.y)
        heading, speed, dx, dy, heading_trig = propose_motion(
            auvs.heading, auvs.speed, alive0, speed_fraction, turn_fraction, cu, cv, cfg.auv, dt
        )
        x0, y0 = auvs.x, auvs.y

        mob = state.moving_obstacles
        mob_x0, mob_y0 = mob.x, mob.y  # the stepper rebinds x and y, never writes into these
        self._moving_stepper(mob, rng, dt)
        advance_target(state.target, cfg.target, cfg.workspace, state.static_obstacles, x0, y0, alive0, rng, dt)

        # One swept test of every AUV against every circle: static obstacles (M),
        # moving obstacles (O, relative motion) and the other AUVs (N, relative
        # motion; wrecks have zero displacement). Columns keep that order.
        body = cfg.auv.body_radius
        sob = state.static_obstacles
        reach = geometry.reach
        if jit.ENABLED or x0.size * reach.shape[2] <= _DENSE_PAIRS:  # every pair and the walls in one pass
            s_all, s_circles, s_wall, s_first, collided = contacts.swept_dense(
                x0, y0, dx, dy, sob.x, sob.y, mob_x0, mob_y0, mob.x, mob.y, reach, geometry.reach2, alive0,
                auvs.min_clearance, float(cfg.workspace.width), float(cfg.workspace.height), float(body),
            )  # fmt: skip
            pairs = (self._flat_indices(s_all.size), s_all.reshape(-1))
        else:  # many pairs, no compiled kernel: cull first
            zeros_m = np.zeros(sob.x.shape)
            circle_dx = np.concatenate([zeros_m, mob.x - mob_x0, dx], axis=1)  # (B, C)
            circle_dy = np.concatenate([zeros_m, mob.y - mob_y0, dy], axis=1)
            circle_x = np.concatenate([sob.x, mob_x0, x0], axis=1)
            circle_y = np.concatenate([sob.y, mob_y0, y0], axis=1)
            s_circles, pairs = contacts.swept_contacts(
                alive0, x0, y0, dx, dy, circle_x, circle_y, circle_dx, circle_dy, reach, geometry.reach32,
                self._num_obstacle_columns, self._cull_margin, auvs.min_clearance,
            )  # fmt: skip
            s_wall = boundary_contact(x0, y0, dx, dy, cfg.workspace.width, cfg.workspace.height, body)
            s_first = np.minimum(s_circles, s_wall)
            collided = alive0 & (s_first <= 1.0)
        any_collision = bool(np.logical_or.reduce(collided, axis=None))
        if any_collision:
            collided, collision_kind, frac = contacts.resolve_contacts_kernel(
                alive0, x0, y0, dx, dy, s_circles, s_wall, s_first, collided, *pairs, reach.shape[2],
                self._column_kind, self._pair_reach,
            )  # fmt: skip
            dx, dy = dx * frac, dy * frac
            # Propulsion energy up to the contact, then the wreck is at rest.
            auvs.energy += speed**3 * dt * frac
            speed = np.where(collided, 0.0, speed)
            auvs.alive = alive0 & ~collided
            auvs.collision = np.where(collided, collision_kind, auvs.collision).astype(np.int8)
        else:
            collision_kind = np.zeros(collided.shape, dtype=np.int8)
            # x * 1.0 is x: skip the multiplication at the paper's dt = 1.
            auvs.energy += speed**3 * dt if dt != 1.0 else speed**3
        # Positions, turn and speed-jump counts, ground velocity and distance (core/records.py).
        auvs.x, auvs.y, auvs.turn_sign, auvs.ground_vx, auvs.ground_vy = advance_records(
            x0, y0, dx, dy, auvs.heading, heading, auvs.speed, speed, auvs.turn_sign, auvs.turns,
            auvs.turns_by_threshold, auvs.speed_jumps, auvs.distance, self._turn_thresholds,
            float(cfg.speed_jump_threshold), float(dt),
        )  # fmt: skip
        auvs.heading = heading
        auvs.speed = speed

        if cfg.target.motion != "static":
            cap.x, cap.y = capture_mod.capture_points(state.target.x, state.target.y, cfg.capture)
        n_alive = np.add.reduce(auvs.alive, axis=1)
        failed = n_alive < cfg.capture.num_points
        if cfg.capture.reassign_every_step:
            redo = ~failed
        elif any_collision:
            redo = (collided & (cap.assignment >= 0)).any(axis=1) & ~failed
        else:
            redo = None
        if redo is not None and redo.any():
            rows = np.flatnonzero(redo)
            cost = capture_mod.assignment_cost(
                auvs.x[rows], auvs.y[rows], cap.x[rows], cap.y[rows],
                state.target.x[rows], state.target.y[rows], cfg.capture.assignment_cost,
            )  # fmt: skip
            cap.assignment[rows] = capture_mod.assign_points(cost, auvs.alive[rows])
        if any_collision:
            cap.assignment = np.where(auvs.alive, cap.assignment, -1)
        # Occupancy, time, the points' records and success in one pass (capture.hold_points).
        point_occupied, auv_occupies, distance_after, cap.first_held, success = capture_mod.hold_points(
            auvs.x, auvs.y, auvs.alive, cap.assignment, cap.x, cap.y, float(cfg.capture.occupy_distance),
            cap.held_steps, cap.first_held, state.t, failed,
        )  # fmt: skip
        cap.occupied = point_occupied
        cap.auv_occupies = auv_occupies
        cap.distance = distance_after
        return StepEvents(
            collided=collided,
            collision_kind=collision_kind,
            distance_before=distance_before,
            distance_after=distance_after,
            auv_occupies=auv_occupies,
            point_occupied=point_occupied,
            success=success,
            failed=failed,
            heading_trig=heading_trig,
        )

    def _flat_indices(self, size: int) -> np.ndarray:
        """``arange(size)``, kept between steps of the same batch size."""
        if self._flat.size != size:
            self._flat = np.arange(size)
        return self._flat

    def _redraw_unreachable(
        self,
        static: StaticObstacleState,
        starts: np.ndarray,
        px: np.ndarray,
        py: np.ndarray,
        keep_x: np.ndarray,
        keep_y: np.ndarray,
        rng: RandomSource,
        max_rounds: int = 50,
    ) -> None:
        """Redraw, in place, the static layouts of worlds whose capture points some AUV cannot reach."""
        cfg = self.config
        todo = np.arange(starts.shape[0])
        for _ in range(max_rounds):
            ok = reachable(
                cfg, static.x[todo], static.y[todo], static.radius[todo],
                starts[todo, :, 0], starts[todo, :, 1], px[todo], py[todo],
            )  # fmt: skip
            todo = todo[~ok]
            if todo.size == 0:
                return
            fresh = generate_static_obstacles(
                cfg.static_obstacles, cfg.workspace, keep_x[todo], keep_y[todo], rows_of(rng, todo)
            )
            static.x[todo], static.y[todo], static.radius[todo] = fresh.x, fresh.y, fresh.radius
        raise RuntimeError(
            f"no layout with every capture point reachable in {max_rounds} draws: "
            "lower static_obstacles.count or radius_range"
        )
