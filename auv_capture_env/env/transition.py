"""One batch transition for every env face: the episode rules of ``auv_capture_v1``, written once.

:class:`Transition` takes the state of ``B`` worlds (a :class:`Batch`) and a
batch of decoded actions and returns, for all ``B`` worlds, the observations,
rewards, reward parts, terminations, truncations and info arrays of the step
(a :class:`StepResult`), after the model of Gymnasium's functional env
(``gymnasium.experimental.functional.FuncEnv``) and Jumanji's
``step(state, action) -> (state, timestep)``. The faces are thin adapters
over it:

* :class:`~auv_capture_env.env.parallel_env.AUVCaptureEnv` (B = 1): hands the
  per-agent action dict to :meth:`ActionDecoder.from_agents
  <auv_capture_env.env.actions.ActionDecoder.from_agents>`, and turns the
  arrays of world 0 into the per-agent dicts of PettingZoo;
* :class:`~auv_capture_env.vector.vector_env.AUVCaptureVectorEnv` (B worlds):
  hands the action array to :meth:`ActionDecoder.from_array
  <auv_capture_env.env.actions.ActionDecoder.from_array>`, restarts the
  worlds whose episode ended (:meth:`Transition.restart`) and returns the
  arrays.

Both take their config, reset-argument checks, spaces and reset report
from :mod:`auv_capture_env.env.contract`, and their action checks and
clipping from :attr:`Transition.decoder` (one rule set,
:meth:`~auv_capture_env.env.actions.ActionDecoder.check_values`).

The rules that live here and nowhere else:

* the order of the random draws of a reset (:meth:`Transition.reset`: the
  core's reset, then the measured current, then the sonar) and of a step
  (:meth:`Transition.step`: the core's step, then the measured current, then
  the sonar);
* the reward: the named parts of :func:`~auv_capture_env.env.rewards.reward_parts`
  and their weighted sum;
* the episode end (:func:`episode_end_numpy`, compiled as :data:`episode_end`):
  success (all points occupied) or failure (fewer AUVs than points)
  terminates every live AUV; a collision terminates the AUV; the world is
  truncated at ``max_steps`` unless it terminated; AUVs that were not live
  at the step's start get neither;
* the episode metrics of the worlds that ended
  (:func:`~auv_capture_env.metrics.episode_metrics_columns`, capture time =
  the step of success);
* the observation (and grid) rows of AUVs scrapped before the step stay as
  they were.

The :class:`Batch` is updated in place (the core's state is mutable); nothing
else is kept between calls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_capture_env.core.geometry import EpisodeGeometry, episode_geometry
from auv_capture_env.core.jit import kernel
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.random import RandomSource
from auv_capture_env.core.state import WorldState
from auv_capture_env.core.step import Simulator
from auv_capture_env.env.actions import ActionDecoder
from auv_capture_env.env.grid import GridBuilder
from auv_capture_env.env.observations import ObservationBuilder
from auv_capture_env.env.rewards import reward_weights, step_rewards
from auv_capture_env.metrics import episode_metrics_columns

__all__ = ["Batch", "StepResult", "Transition"]


@dataclass
class Batch:
    """What a face carries from one call to the next for its ``B`` worlds.

    Attributes:
        world: The core's state.
        true_current: True current ``(u, v)``, each ``(B, N)``, at the AUVs.
        current: The current as the AUVs measure it (noise included).
        sonar: Sonar ranges ``(B, N, beams)``.
        obs: Observation vectors ``(B, N, D)`` float32.
        grid: Grid observations ``(B, N, C, k, k)`` float32, or ``None`` when ``grid.enabled`` is off.
        geometry: What stays fixed within each world's episode (contact and
            sonar radii), built at its reset and passed to the step and the sonar.
    """

    world: WorldState
    true_current: tuple[np.ndarray, np.ndarray]
    current: tuple[np.ndarray, np.ndarray]
    sonar: np.ndarray
    obs: np.ndarray
    grid: np.ndarray | None
    geometry: EpisodeGeometry


@dataclass
class StepResult:
    """One step of ``B`` worlds, as arrays (``B`` first).

    Attributes:
        obs: Observations ``(B, N, D)`` float32 after the step (rows of AUVs out before it frozen).
        grid: Grid observations ``(B, N, C, k, k)`` or ``None``.
        rewards: ``(B, N)`` float64, the weighted sum of ``parts`` (0 for slots not active).
        parts: ``(P, B, N)`` float64 reward parts in :data:`~auv_capture_env.env.rewards.REWARD_PARTS` order.
        active: ``(B, N)`` slots live at the step's start (the agents the step describes).
        terminations: ``(B, N)`` active slots that terminated.
        truncations: ``(B, N)`` active slots that were truncated.
        collided: ``(B, N)`` scrapped in this step.
        collision_kind: ``(B, N)`` int8 code of this step's collision.
        occupied: ``(B, N)`` holds its assigned point (a copy).
        distance_to_point: ``(B, N)`` distance to the assigned point (a copy).
        assigned_point: ``(B, N)`` assigned point after the step, -1 for none (a copy).
        success: ``(B,)`` every point occupied.
        terminated: ``(B,)`` the episode ended by success or failure.
        truncated: ``(B,)`` the episode ended by ``max_steps``.
        done: ``(B,)`` ``terminated | truncated``.
        final_metrics: The episode metrics of the worlds that ended, in the order of
            ``np.flatnonzero(done)``, as :func:`~auv_capture_env.metrics.episode_metrics_columns`
            arrays; ``None`` when none ended.
    """

    obs: np.ndarray
    grid: np.ndarray | None
    rewards: np.ndarray
    parts: np.ndarray
    active: np.ndarray
    terminations: np.ndarray
    truncations: np.ndarray
    collided: np.ndarray
    collision_kind: np.ndarray
    occupied: np.ndarray
    distance_to_point: np.ndarray
    assigned_point: np.ndarray
    success: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    done: np.ndarray
    final_metrics: dict[str, Any] | None


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def episode_end_numpy(
    active: np.ndarray,
    collided: np.ndarray,
    kinds: np.ndarray,
    success: np.ndarray,
    failed: np.ndarray,
    t: np.ndarray,
    max_steps: int,
    frozen: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """The episode rules of one step (the numpy reference of :data:`episode_end`).

    Success or failure terminates the world, ``max_steps`` truncates it
    unless it terminated; an AUV terminates when it collides or its world
    terminates, and is truncated with its world unless it terminated; slots
    not ``active`` get neither. Every event of a ``frozen`` world is dropped.

    Args:
        active: ``(B, N)`` slots live at the step's start.
        collided: ``(B, N)`` scrapped in this step.
        kinds: ``(B, N)`` int8 collision kind codes.
        success: ``(B,)`` every point occupied.
        failed: ``(B,)`` fewer live AUVs than points.
        t: ``(B,)`` step count after the step.
        max_steps: The episode length limit.
        frozen: ``(B,)`` worlds that did not take the step.

    Returns:
        ``(collided, kinds, success, terminated, truncated, done,
        terminations, truncations, any_done)``: the first three with the
        frozen worlds' events dropped, then the world flags ``(B,)``, the
        slot flags ``(B, N)`` and whether any world is done.
    """
    terminated = success | failed
    truncated = ~terminated & (t >= max_steps)
    if bool(np.logical_or.reduce(frozen, axis=None)):
        collided = collided & ~frozen[:, None]
        kinds = np.where(frozen[:, None], 0, kinds).astype(np.int8)
        success = success & ~frozen
        terminated = terminated & ~frozen
        truncated = truncated & ~frozen
    done = terminated | truncated
    terminations = active & (collided | terminated[:, None])
    truncations = active & truncated[:, None] & ~terminations
    return collided, kinds, success, terminated, truncated, done, terminations, truncations, bool(done.any())


def _end_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random arguments of :data:`episode_end`."""
    b, n = int(rng.integers(1, 6)), int(rng.integers(1, 7))
    flags = [rng.random((b, n)) < p for p in (0.8, 0.2)]
    return (
        flags[0], flags[1], rng.integers(0, 5, (b, n)).astype(np.int8), rng.random(b) < 0.3, rng.random(b) < 0.2,
        rng.integers(0, 30, b), int(rng.integers(1, 30)), rng.random(b) < rng.choice([0.0, 0.3]),
    )  # fmt: skip


# Kernel/reference pair with episode_end_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks episode_end against it bit for bit.
@kernel(reference=episode_end_numpy, example=_end_example)
def episode_end(
    active: np.ndarray,
    collided: np.ndarray,
    kinds: np.ndarray,
    success: np.ndarray,
    failed: np.ndarray,
    t: np.ndarray,
    max_steps: int,
    frozen: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]:
    """:func:`episode_end_numpy`, which documents it, in one compiled pass (new arrays)."""
    b, n = active.shape
    out_collided = np.empty((b, n), dtype=np.bool_)
    out_kinds = np.empty((b, n), dtype=np.int8)
    out_success = np.empty(b, dtype=np.bool_)
    terminated = np.empty(b, dtype=np.bool_)
    truncated = np.empty(b, dtype=np.bool_)
    done = np.empty(b, dtype=np.bool_)
    terminations = np.empty((b, n), dtype=np.bool_)
    truncations = np.empty((b, n), dtype=np.bool_)
    any_done = False
    for w in range(b):
        keep = not frozen[w]
        ended = success[w] or failed[w]
        terminated[w] = ended and keep
        truncated[w] = (not ended) and t[w] >= max_steps and keep
        out_success[w] = success[w] and keep
        done[w] = terminated[w] or truncated[w]
        any_done = any_done or done[w]
        for i in range(n):
            hit = collided[w, i] and keep
            out_collided[w, i] = hit
            out_kinds[w, i] = kinds[w, i] if keep else 0
            terminations[w, i] = active[w, i] and (hit or terminated[w])
            truncations[w, i] = active[w, i] and truncated[w] and not terminations[w, i]
    return out_collided, out_kinds, out_success, terminated, truncated, done, terminations, truncations, any_done


class Transition:
    """The reset and the step of ``B`` worlds of one config (see the module docstring).

    Args:
        config: The env's config; ``grid.enabled`` adds the grid observation.
    """

    def __init__(self, config: EnvConfig) -> None:
        self.config = config
        self.sim = Simulator(config)
        self.decoder = ActionDecoder(config)
        self.observations = ObservationBuilder(config)
        self.grids: GridBuilder | None = GridBuilder(config) if config.grid.enabled else None
        self._weights = reward_weights(config)
        self._max_steps = config.max_steps

    # ------------------------------------------------------------ reset
    def reset(self, rng: RandomSource, num_worlds: int) -> Batch:
        """Start an episode in ``num_worlds`` worlds drawn from ``rng``; returns their batch."""
        world = self.sim.reset(rng, num_worlds)
        return self._sense(world, episode_geometry(self.config, world), rng)

    def _sense(
        self,
        world: WorldState,
        geometry: EpisodeGeometry,
        rng: RandomSource,
        heading_trig: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> Batch:
        """Current, sonar, observations (and grids) of ``world``, drawing their noise from ``rng`` in that order.

        ``heading_trig``: the cosine and sine of the AUVs' headings, when the caller has them.
        """
        a = world.auvs
        builder = self.observations
        true_current = self.sim.current_at(world, a.x, a.y)
        current = builder.measured_current(*true_current, rng)
        # cos/sin of the headings computed once for the sonar and the observations.
        trig = (np.cos(a.heading), np.sin(a.heading)) if heading_trig is None else heading_trig
        sonar = builder.sonar(world, rng, geometry, heading_trig=trig)
        obs = builder.observations(world, sonar, *current, heading_trig=trig)
        grid = None if self.grids is None else self.grids.grids(world, *current)
        return Batch(world, true_current, current, sonar, obs, grid, geometry)

    def restart(self, batch: Batch, rows: np.ndarray, rng: RandomSource) -> None:
        """Start the next episode of worlds ``rows`` of ``batch`` in place, drawing from ``rng`` (their rows).

        ``batch.obs`` (and ``batch.grid``) become new arrays holding the first
        observations of those worlds, so arrays a previous :meth:`step`
        returned are left as they were.
        """
        first = self.reset(rng, len(rows))
        batch.world.put_rows(rows, first.world)
        batch.geometry.put_rows(rows, first.geometry)
        for whole, part in ((batch.true_current, first.true_current), (batch.current, first.current)):
            whole[0][rows], whole[1][rows] = part
        batch.sonar[rows] = first.sonar
        obs = batch.obs.copy()
        obs[rows] = first.obs
        batch.obs = obs
        if batch.grid is not None:
            assert first.grid is not None
            grid = batch.grid.copy()
            grid[rows] = first.grid
            batch.grid = grid

    # ------------------------------------------------------------- step
    @staticmethod
    def active_slots(batch: Batch, frozen: np.ndarray | None = None) -> np.ndarray:
        """``(B, N)`` slots the next step acts on: live AUVs of the worlds not ``frozen`` (a new array)."""
        active = batch.world.auvs.alive.copy()
        if frozen is not None:
            active &= ~frozen[:, None]
        return active

    def step(
        self,
        batch: Batch,
        actions: np.ndarray,
        active: np.ndarray,
        rng: RandomSource,
        frozen: np.ndarray | None = None,
    ) -> StepResult:
        """Advance the ``B`` worlds of ``batch`` by one step (in place) and describe the step.

        Args:
            batch: The worlds, as :meth:`reset` (or the previous step) left them.
            actions: Decoded actions ``(B, N, 2)`` float64 in ``[-1, 1]`` or
                ``(B, N)`` int64 (``discrete``), zero in the slots not ``active``.
            active: :meth:`active_slots` of ``batch`` (and ``frozen``).
            rng: The worlds' random source.
            frozen: ``(B,)`` worlds that do not take this step (they restart
                instead): every event of theirs is dropped, and their slots
                must be out of ``active``. ``None``: none.

        Returns:
            The step's :class:`StepResult`.
        """
        cfg, sim = self.config, self.sim
        state = batch.world
        all_active = bool(np.logical_and.reduce(active, axis=None))
        speed_fraction, turn_fraction = self.decoder.to_controls(actions, state.auvs.heading)
        assignment_before = state.capture.assignment.copy()
        previous_obs, previous_grid = batch.obs, batch.grid
        events = sim.step(state, speed_fraction, turn_fraction, rng, batch.geometry)
        sensed = self._sense(state, batch.geometry, rng, events.heading_trig)
        batch.true_current, batch.current, batch.sonar = sensed.true_current, sensed.current, sensed.sonar
        obs, grid = sensed.obs, sensed.grid
        if not all_active:  # rows of AUVs scrapped before this step stay as they were
            np.copyto(obs, previous_obs, where=~active[:, :, None])
            if grid is not None and previous_grid is not None:
                np.copyto(grid, previous_grid, where=~active[:, :, None, None, None])
        batch.obs, batch.grid = obs, grid
        parts, rewards = step_rewards(self._weights, cfg, state, events, active, assignment_before)

        collided, kinds, success, terminated, truncated, done, terminations, truncations, any_done = episode_end(
            active, events.collided, events.collision_kind, events.success, events.failed, state.t,
            self._max_steps, np.zeros(len(state.t), dtype=bool) if frozen is None else frozen,
        )  # fmt: skip
        final_metrics = None
        if any_done:
            rows = np.flatnonzero(done)
            ok = success[rows]
            final_metrics = episode_metrics_columns(state, rows, ok, np.where(ok, state.t[rows], -1))
        return StepResult(
            obs=obs,
            grid=grid,
            rewards=rewards,
            parts=parts,
            active=active,
            terminations=terminations,
            truncations=truncations,
            collided=collided,
            collision_kind=kinds,
            # Copies: these arrays are the state's own, and restarted worlds are written into it.
            occupied=events.auv_occupies.copy(),
            distance_to_point=events.distance_after.copy(),
            assigned_point=state.capture.assignment.copy(),
            success=success,
            terminated=terminated,
            truncated=truncated,
            done=done,
            final_metrics=final_metrics,
        )
