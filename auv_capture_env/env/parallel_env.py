"""The ``auv_capture_v1`` PettingZoo parallel environment (one world of the batch-first core)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv

from auv_capture_env.core.agents import agent_names
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.core.views import TeamView, build_team_view
from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.env.contract import (
    MAX_SEED,
    agent_observation_space,
    check_reset_arguments,
    reset_report,
    resolve_config,
    state_space,
)
from auv_capture_env.env.infos import agent_infos
from auv_capture_env.env.transition import Batch, Transition
from auv_capture_env.metrics import agent_metrics, episode_metrics_from_columns

__all__ = ["MAX_SEED", "AUVCaptureEnv", "Observation", "check_reset_arguments", "resolve_config"]

# One agent's observation: the vector, or {"vector": ..., "grid": ...} when grid.enabled.
Observation = np.ndarray | dict[str, np.ndarray]


class AUVCaptureEnv(ParallelEnv[str, Observation, Any]):
    """Multi-AUV cooperative target capture among obstacles and ocean currents.

    ``N`` autonomous underwater vehicles (``auv_0`` ... ``auv_{N-1}``) must
    occupy the ``K`` capture points evenly spaced around a target at the same
    time, while avoiding static and moving obstacles and being carried by an
    ocean current. It reproduces the setting of Section VI of *Multi-AUV
    Collaborative Operation Based on Time-Varying Navigation Map and Dynamic
    Grid Model* (BNWN + VVS): a 300 x 300 workspace, turning radius R = 10,
    capture radius R, occupancy distance D_min = 3, sonar S-angle pi/4.

    ## Agents

    ``possible_agents = ["auv_0", ..., "auv_{N-1}"]`` (``auv.count``, default
    4). An AUV that collides is scrapped: it terminates and leaves
    ``agents``, and its wreck stays where it hit (other AUVs can hit it).

    ## Action Space

    Set by ``action_mode``:

    | mode | space | meaning |
    |---|---|---|
    | ``speed_turn`` (default) | ``Box(-1, 1, (2,), float32)`` | ``a[0]``: speed, -1 stop .. 1 ``max_speed``; ``a[1]``: heading change, -1 .. 1 of the largest the turning radius allows at that speed, ``speed * dt / R`` (positive = counter-clockwise) |
    | ``velocity`` | ``Box(-1, 1, (2,), float32)`` | water-relative velocity command ``a * max_speed`` (norm capped); the heading turns toward it within the turn limit |
    | ``discrete`` | ``Discrete(15)`` | speed ``[0, 0.5, 1][a // 5]`` of ``max_speed``, turn ``[-1, -0.5, 0, 0.5, 1][a % 5]`` |

    Box values outside ``[-1, 1]`` are clipped. NaN or inf, a wrong shape, a
    non-numeric dtype, a discrete value out of range, an action for an unknown
    agent, or a missing action for a live agent raise
    :class:`InvalidActionError` (a ``ValueError``). Actions for agents that
    have already left ``agents`` are ignored, as PettingZoo's own converters
    do (TorchRL and AgileRL send an action for every agent every step).

    ## Observation Space

    By default one float32 vector per agent, ``Box(low, high, (D,))`` with
    finite bounds (with ``grid.enabled``, a dict of this vector and a raster,
    below). Its layout is :attr:`observation_spec`, a
    :class:`~auv_capture_env.env.vector_layout.VectorLayout` of named slices (for the
    default config, ``D = 38``):

    | Field | Size | Meaning |
    |---|---|---|
    | position | 2 | own (x / width, y / height) |
    | heading | 2 | own (cos, sin) of heading |
    | speed | 1 | water-relative speed / max_speed |
    | ground_velocity | 2 | ground velocity of the last step / max_speed |
    | current | 2 | current measured at own position / max_speed |
    | capture_point | 3 | assigned point (dx, dy, distance) / diagonal; zeros when none |
    | target | 4 | target (dx, dy) / diagonal, target velocity / max_speed |
    | teammates | 3 (N - 1) | per other AUV in agent order: (dx, dy) / diagonal, alive |
    | sonar | num_beams | ranges / sonar_range over the field of view, right to left |
    | status | 4 | has a point, occupies it, fraction of points occupied, time left |

    ### The planners' knowledge (optional)

    The scripted policies also know the static obstacle map and, for ``bnwn``,
    the moving obstacles any live teammate's sonar sees. The ``observation``
    section appends the same knowledge after ``status``, so a learned policy
    can be compared with them on equal information (both off by default;
    details in :mod:`auv_capture_env.env.knowledge`):

    | Field | Size | Meaning |
    |---|---|---|
    | static_map | 4 K | ``observation.nearest_static = K``: the K nearest circles of the map, nearest first: (dx, dy, gap to the edge, radius) / diagonal; empty slots (0, 0, 1, 0) |
    | team_sightings | 4 O | ``observation.team_sightings``: per moving obstacle in obstacle order, (seen, dx, dy, gap / diagonal) when a live AUV's sonar covers it this step, else (0, 0, 0, 1) |

    Like the grid, these fields change no dynamics, reward or random draw.

    ### Grid observation (optional)

    With ``grid.enabled`` (``parallel_env(grid={"enabled": True})``), each
    observation is a dict ``{"vector": ..., "grid": ...}`` and the space is
    ``Dict(vector=Box(low, high, (D,)), grid=Box(low, high, (C, k, k)))``, both
    float32: the vector above, unchanged, plus an egocentric raster for CNN
    policies, channels first, ``k = grid.size`` (odd, default 11) cells of side
    ``grid.cell_size`` (default 5) centred on the AUV (in the centre cell
    ``(k // 2, k // 2)``); :attr:`observation_spec` stays the vector's
    layout. With ``grid.heading_up`` (default) the grid turns with the AUV:
    row 0 is the row farthest ahead, column 0 the one farthest to its left,
    so the AUV points "up" when the grid is drawn as an image; otherwise "up"
    is world +y and "right" world +x. :attr:`grid_channels` names the
    ``C = 7`` channels (empty when the grid is off; details in
    :mod:`auv_capture_env.env.grid`):

    | Channel | Name | Range | Meaning |
    |---|---|---|---|
    | 0 | static_obstacles | {0, 1} | cell centre inside a static circle or an AUV wreck, inflated by half a cell diagonal |
    | 1 | moving_obstacles | {0, 1} | the same for the moving obstacles |
    | 2 | teammates | {0, 1} | cell contains another live AUV |
    | 3 | capture_point | {0, 1} | cell contains the AUV's assigned capture point (none when off the grid or unassigned) |
    | 4 | current_u | ``current`` field bounds | current x at the cell centre / max_speed (world axes) |
    | 5 | current_v | ``current`` field bounds | current y at the cell centre / max_speed (world axes) |
    | 6 | outside | {0, 1} | cell centre beyond a wall of the workspace |

    The grid changes no dynamics, reward or random draw: the vectors, rewards
    and infos of an episode are the same with and without it.

    :meth:`state` returns a global vector (layout :attr:`state_spec`) with
    every AUV, the target, capture points, obstacles and the true current, for
    centralized critics.

    ## Rewards

    Per agent, ``sum(weight * part)`` over named parts, weights from
    ``rewards`` (defaults in parentheses): ``progress`` (1.0) decrease of the
    distance to the assigned point / max_speed; ``occupy`` (0.1) 1 while
    holding the point; ``success`` (10) 1 when all points are occupied;
    ``collision`` (10) -1 when scrapped; ``energy`` (0.01)
    ``-(speed / max_speed)^3``; ``time`` (0.01) -1 per step. The parts of
    every step are in ``infos[agent]["reward_parts"]``.

    ## Starting State

    AUVs start at ``auv.starts`` or, by default, near the workspace corners
    facing the target (with optional ``auv.start_jitter``), at rest. The target
    starts at ``target.position`` (150, 150). Static obstacles are
    ``static_obstacles.circles`` or, by default, 20 circles drawn from the
    seed, clear of the starts and capture points; 4 moving obstacles are drawn
    the same way. Capture points are assigned with the Hungarian method.

    ## Episode End

    * Success: all K capture points occupied at once; every live agent
      terminates.
    * Collision: the AUV terminates; once fewer AUVs remain than capture
      points, the mission has failed and every live agent terminates.
    * Truncation: after ``max_steps`` steps (default 200).

    ## Infos

    Every agent's info has the same keys at ``reset`` and at every step, each
    a bool, an int, a float or a fixed-shape float array, so that tensor
    libraries (TorchRL, BenchMARL, AgileRL) can build a spec from the reset
    infos (the layout is written in :mod:`auv_capture_env.env.infos`):
    ``reward_parts`` (float64 array in
    :data:`~auv_capture_env.env.infos.REWARD_PARTS` order, zeros at reset),
    ``collided`` (bool), ``collision_kind`` (int code, names in
    :data:`~auv_capture_env.env.infos.COLLISION_KINDS`: ``none``,
    ``static_obstacle``, ``moving_obstacle``, ``auv``, ``boundary``),
    ``occupied`` (bool), ``assigned_point`` (int, -1 for none),
    ``distance_to_point`` (float).

    Metrics are attributes, not infos: :attr:`agent_metrics` holds, per agent
    that has left, its path length, energy, turns and collision (written in
    the step it leaves); :attr:`episode_metrics` holds the episode's success,
    steps, capture time, path lengths, energy and collisions once the episode
    has ended (``None`` before; see
    :func:`auv_capture_env.metrics.episode_metrics`). :meth:`reset` clears
    both.

    ## Arguments

    ``parallel_env(render_mode=None, config=None, scenario=None, **sections)``:
    ``max_cycles`` (PettingZoo's name) is accepted as an alias of
    ``max_steps``;
    ``scenario`` is a shipped scenario name (see
    :func:`auv_capture_env.scenarios.list_scenarios`) or a path to a YAML
    file; ``config`` is an :class:`~auv_capture_env.core.params.EnvConfig` or
    a mapping (not both); keyword sections are merged over either, e.g. ``parallel_env(auv={"count": 6},
    current={"kind": "vortex"}, max_steps=300)``. Sections: ``workspace``,
    ``auv``, ``target``, ``capture``, ``static_obstacles``,
    ``moving_obstacles``, ``current``, ``sensors``, ``grid``, ``observation``, ``rewards``, and the
    scalars ``max_steps``, ``action_mode``, ``dt``. Unknown keys, wrong types
    and out-of-range values raise :class:`~auv_capture_env.core.params.ConfigError`.
    ``render_mode``: ``None``, ``"rgb_array"`` (frames as arrays) or
    ``"human"`` (a matplotlib window). Planners can add drawings with
    :meth:`set_render_overlays`.

    ## Seeding

    ``reset(seed=...)`` creates the env's single ``np.random.Generator``
    (Gymnasium's ``seeding.np_random``); everything random (layouts, moving
    obstacles, current parameters, noise) draws from it. ``reset()`` without a
    seed continues the same generator. Seeds are ints in ``0 .. 2**62 - 1``
    (:data:`MAX_SEED`, the same bound as the vector env's).

    ## Version History

    * v1, later addition (issue 35): once the episode has ended, ``step({})``
      returns five empty dicts instead of raising (PettingZoo's converted envs
      do the same; SuperSuit's ``black_death_v3`` relies on it); any other
      action dict still raises. Trajectories are unchanged, bit for bit.
    * v1, later addition (issue 14): the ``observation`` section
      (``nearest_static``, ``team_sightings``) can append the fields
      ``static_map`` and ``team_sightings``; both are off by default, so the
      observations of every existing config are unchanged, bit for bit.
    * v1, later addition (issue 18): :attr:`episode_metrics` gains
      ``point_held_steps`` and ``point_first_held`` (per capture point) and
      ``target_path_length``, and the world state carries the counters they
      are read from (``CaptureState.held_steps``, ``first_held``,
      ``TargetState.distance``); ``target.evasion`` picks the evasive
      target's rule, its default ``weighted`` being the rule so far. Infos,
      observations, rewards and trajectories of every existing config are
      unchanged, bit for bit.
    * v1: infos have fixed numeric keys from ``reset`` on (``reward_parts``
      an array, ``collision_kind`` an int code); ``agent_metrics`` and
      ``episode_metrics`` moved from the infos to attributes of the env;
      actions for agents that already left are ignored instead of raising;
      ``max_cycles`` is accepted as an alias of ``max_steps``. Observations,
      rewards and trajectories are those of v0, bit for bit.
      ``auv_capture_v0`` stays importable, deprecated, with v0's infos.
    * v0: initial release; the optional grid observation (``grid`` section,
      off by default) was added within v0 and leaves the default
      observations unchanged. The compiled kernels of
      :mod:`auv_capture_env.core.jit` (also within v0) change no result:
      ``AUV_CAPTURE_JIT=0`` gives the same values bit for bit.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "name": "auv_capture_v1",
        "render_modes": ["rgb_array", "human"],
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        render_mode: str | None = None,
        config: EnvConfig | Mapping[str, Any] | None = None,
        scenario: str | None = None,
        **sections: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        config = resolve_config(config, scenario, **sections)
        self.config: EnvConfig = config
        self.render_mode = render_mode
        n = config.auv.count
        self.possible_agents = agent_names(n)
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._transition = transition = Transition(config)
        self._obs_builder = transition.observations
        self._decoder = transition.decoder
        self.observation_spec = self._obs_builder.layout
        self.state_spec = self._obs_builder.state_layout
        #: Names of the grid channels (empty when ``grid.enabled`` is false).
        self.grid_channels: tuple[str, ...] = () if transition.grids is None else transition.grids.channels
        obs_space = agent_observation_space(transition)
        # One space object per agent, built once: PettingZoo checks identity across calls.
        self.observation_spaces = {a: obs_space for a in self.possible_agents}
        self.action_spaces = {a: self._decoder.space for a in self.possible_agents}
        self.state_space = state_space(transition)
        self.np_random: np.random.Generator | None = None
        self.np_random_seed: int | None = None
        self._batch: Batch | None = None
        #: Metrics of the episode (:func:`~auv_capture_env.metrics.episode_metrics`) once it has
        #: ended, ``None`` before; cleared by :meth:`reset`.
        self.episode_metrics: dict[str, Any] | None = None
        #: Metrics of each agent that has left (:func:`~auv_capture_env.metrics.agent_metrics`),
        #: written in the step it leaves; cleared by :meth:`reset`.
        self.agent_metrics: dict[str, dict[str, Any]] = {}
        self._live_keys: set[str] = set()
        self._renderer: Any = None
        self._viewer: Any = None
        self._overlays: list[dict[str, Any]] | None = None

    # ------------------------------------------------------------- spaces
    def observation_space(self, agent: str) -> spaces.Space:
        """The observation space of ``agent`` (the same object every call)."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        """The action space of ``agent`` (the same object every call)."""
        return self.action_spaces[agent]

    # -------------------------------------------------------------- reset
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Observation], dict[str, dict[str, Any]]]:
        """Start an episode.

        Args:
            seed: Seeds the env's generator; ``None`` continues it (or seeds
                from entropy on the first reset).
            options: Accepted for API compatibility and ignored: this env has
                no reset options (PettingZoo's API test passes some).

        Returns:
            ``(observations, infos)`` per agent.
        """
        check_reset_arguments(seed, options)
        if seed is not None or self.np_random is None:
            self.np_random, self.np_random_seed = seeding.np_random(None if seed is None else int(seed))
        assert self.np_random is not None
        batch = self._batch = self._transition.reset(self.np_random, 1)
        self.agents = list(self.possible_agents)
        self._live_keys = set(self.agents)
        self.episode_metrics = None
        self.agent_metrics = {}
        report, n = reset_report(batch.world, 0), len(self.possible_agents)
        infos = agent_infos(
            self.agents,
            self._index,
            None,
            [False] * n,
            [0] * n,
            report["occupied"].tolist(),
            report["assigned_point"].tolist(),
            report["distance_to_point"].tolist(),
        )
        rows = batch.obs[0]
        obs: dict[str, Observation] = {a: rows[i] for i, a in enumerate(self.agents)}
        if batch.grid is not None:
            obs = self._with_grids(obs, batch.grid)
        return obs, infos

    def _with_grids(self, vectors: Mapping[str, Any], grid: np.ndarray) -> dict[str, Observation]:
        """Per-agent ``{"vector": ..., "grid": ...}`` from the agents' vectors (grid enabled)."""
        index = self._index
        return {a: {"vector": v, "grid": grid[0, index[a]]} for a, v in vectors.items()}

    # --------------------------------------------------------------- step
    def step(self, actions: Mapping[str, Any]) -> tuple[
        dict[str, Observation], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict[str, Any]]
    ]:  # fmt: skip
        """Advance one step.

        Args:
            actions: One action per agent in :attr:`agents`.

        Returns:
            ``(observations, rewards, terminations, truncations, infos)``, per
            agent that was live at the start of the step.

        Once the episode has ended (``agents`` is empty), ``step({})`` returns
        five empty dicts and changes nothing, as PettingZoo's converted envs do;
        any other call needs :meth:`reset` first.

        Raises:
            RuntimeError: Before :meth:`reset`, or after the episode ended with
                actions for some agent.
            InvalidActionError: A malformed, missing or misaddressed action.
        """
        batch = self._batch
        if batch is None:
            raise RuntimeError("step() called before reset()")
        if not self.agents:
            if isinstance(actions, Mapping) and not actions:
                # No agent is left to act: the empty step of PettingZoo's own converters
                # (aec_to_parallel). SuperSuit's black_death_v3 reads the end of the
                # episode from it (its all() over no agents is true).
                return {}, {}, {}, {}, {}
            raise RuntimeError("step() called after the episode ended; call reset() first")
        if type(actions) is not dict and not isinstance(actions, Mapping):
            raise InvalidActionError(f"actions must be a dict of agent -> action, got {type(actions).__name__}")
        live = self.agents
        if actions.keys() != self._live_keys:
            unknown = [a for a in actions if a not in self._index]
            if unknown:
                raise InvalidActionError(f"actions for unknown agents {unknown}; agents are {self.possible_agents}")
            missing = [a for a in live if a not in actions]
            if missing:
                raise InvalidActionError(f"missing actions for live agents {missing}")
            # What is left are actions for agents that already left: ignored, as PettingZoo's converters do.
        transition = self._transition
        active = transition.active_slots(batch)  # the live agents' slots, in agent order
        full = self._decoder.from_agents(live, [actions[a] for a in live], active)
        rng = self.np_random
        assert rng is not None  # set by reset()
        out = transition.step(batch, full, active, rng)

        # World 0's arrays as per-agent dicts, for the agents live at the step's start.
        state = batch.world
        reward = out.rewards[0].tolist()
        term_rows, trunc_rows = out.terminations[0].tolist(), out.truncations[0].tolist()
        obs, rewards, terms, truncs = {}, {}, {}, {}
        obs_rows = out.obs[0]
        for agent in live:
            i = self._index[agent]
            obs[agent] = obs_rows[i]
            rewards[agent] = reward[i]
            terms[agent] = term = term_rows[i]
            truncs[agent] = trunc = trunc_rows[i]
            if term or trunc:
                self.agent_metrics[agent] = agent_metrics(state, 0, i)
        infos = agent_infos(
            live,
            self._index,
            out.parts[:, 0].T,
            out.collided[0].tolist(),
            out.collision_kind[0].tolist(),
            out.occupied[0].tolist(),
            out.assigned_point[0].tolist(),
            out.distance_to_point[0].tolist(),
        )
        if out.final_metrics is not None:  # the episode ended
            self.episode_metrics = episode_metrics_from_columns(out.final_metrics)[0]
            self.agents = []
        elif any(terms.values()):  # scrapped AUVs leave
            self.agents = [a for a in live if not terms[a]]
        self._live_keys = set(self.agents)
        if out.grid is not None:
            obs = self._with_grids(obs, out.grid)
        return obs, rewards, terms, truncs, infos

    # ---------------------------------------------------------- extras
    def state(self) -> np.ndarray:
        """Global state vector (layout :attr:`state_spec`)."""
        if self._batch is None:
            raise RuntimeError("state() called before reset()")
        return self._obs_builder.global_state(self._batch.world, *self._batch.true_current)[0]

    def team_view(self) -> TeamView:
        """What every AUV may know now (B = 1), for scripted policies."""
        batch = self._batch
        if batch is None:
            raise RuntimeError("team_view() called before reset()")
        current_u, current_v = batch.current
        return build_team_view(self.config, batch.world, current_u, current_v, batch.sonar)

    @property
    def world_state(self) -> WorldState:
        """The core's state (B = 1); read it, do not modify it."""
        if self._batch is None:
            raise RuntimeError("world_state read before reset()")
        return self._batch.world

    def set_render_overlays(self, overlays: list[dict[str, Any]] | None) -> None:
        """Extra drawings for the next frames: a policy's waypoints, sub-targets, ellipses...

        The list holds plain-data dicts (see :mod:`auv_capture_env.render.overlays`
        for the kinds and fields); :func:`auv_capture_env.rollout.run_episode`
        passes a policy's ``overlays()`` here each step when the policy has one.
        ``None`` clears them.
        """
        if overlays is not None:
            from auv_capture_env.render.overlays import validate_overlays

            validate_overlays(overlays)
        self._overlays = overlays

    def render(self) -> np.ndarray | None:
        """Draw the current state.

        Returns:
            With ``render_mode="rgb_array"``, an RGB frame ``(H, W, 3)`` uint8;
            with ``"human"``, ``None`` after showing the frame in a matplotlib
            window; with no render mode, ``None``.
        """
        if self.render_mode is None:
            return None
        if self._batch is None:
            raise RuntimeError("render() called before reset()")
        from auv_capture_env.render.frame import FrameRenderer

        if self._renderer is None:
            self._renderer = FrameRenderer(self.config)
        frame = self._renderer.render(self._batch.world, world=0, overlays=self._overlays)
        if self.render_mode == "human":
            if self._viewer is None:
                from auv_capture_env.render.human import HumanViewer

                self._viewer = HumanViewer(title=self.metadata["name"], fps=self.metadata["render_fps"])
            self._viewer.show(frame)
            return None
        return frame

    @property
    def renderer(self) -> Any:
        """The frame renderer once :meth:`render` has run (it keeps the trajectories), else ``None``."""
        return self._renderer

    def close(self) -> None:
        """Release the renderer and close the window of ``render_mode="human"``."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
