"""``AUVCaptureVectorEnv``: B worlds of ``auv_capture_v1`` stepped in one call on the batch-first core."""

from __future__ import annotations

from collections.abc import Mapping
from enum import Enum
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from gymnasium import spaces

from auv_capture_env.core import jit
from auv_capture_env.core.agents import agent_names
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.core.random import BatchedGenerator
from auv_capture_env.core.state import COLLISION_KINDS, WorldState
from auv_capture_env.env.contract import (
    agent_observation_space,
    batched_space,
    check_reset_arguments,
    reset_report,
    resolve_config,
)
from auv_capture_env.env.rewards import REWARD_PARTS, parts_as_dict
from auv_capture_env.env.transition import Batch, Transition
from auv_capture_env.metrics import episode_metrics_columns
from auv_capture_env.vector.infos import masked, read_only, spread_rows, zeros_like_layout
from auv_capture_env.vector.limits import check_batch, episode_seeds

if TYPE_CHECKING:
    from auv_capture_env.vector.gym import AUVCaptureGymVectorEnv

__all__ = ["AUTORESET_MODES", "AUVCaptureVectorEnv"]

AUTORESET_MODES = ("same_step", "next_step")
"""The autoreset modes the vector env offers (Gymnasium's names)."""


class AUVCaptureVectorEnv:
    """``num_envs`` worlds of ``auv_capture_v1``, stepped together; each behaves as its own ``parallel_env``.

    World ``b`` gives the same observations, rewards, terminations,
    truncations, reward parts and episode metrics as a lone
    :class:`~auv_capture_env.env.parallel_env.AUVCaptureEnv` of the same
    config reset with the same seed and given the same actions: the whole
    batch goes through the same batch-first core, and every world draws its
    random numbers from its own generator (see Seeding). Numpy only: no torch,
    no SB3 (the SB3 ``VecEnv`` face lives in ``auv_capture_env.rl``).

    ## Arguments

    ``AUVCaptureVectorEnv(num_envs, config=None, scenario=None, **sections)``:
    ``num_envs`` worlds (B >= 1); ``config``, ``scenario`` and keyword
    sections as for ``auv_capture_v1.parallel_env``. With the grid
    observation (``grid.enabled``) the observations are a dict
    ``{"vector": (B, N, D), "grid": (B, N, C, k, k)}``, equal world by world
    to the parallel env's (the Gymnasium and SB3 adapters take the vector
    observation only, and say so).

    ## Spaces and shapes

    ``B = num_envs`` worlds, ``N = num_agents`` AUV slots per world (agent
    ``i`` is ``possible_agents[i]``), ``D`` observation size.

    | attribute | value |
    |---|---|
    | ``single_observation_space`` | one agent's ``Box(low, high, (D,), float32)``, as in ``parallel_env`` |
    | ``single_action_space`` | one agent's action space: ``Box(-1, 1, (2,), float32)`` or ``Discrete(15)`` |
    | ``observation_space`` | ``Box`` of shape ``(B, N, D)`` |
    | ``action_space`` | ``Box(-1, 1, (B, N, 2))`` or ``MultiDiscrete`` of shape ``(B, N)`` |
    | ``observation_spec`` | the named slices of the ``D`` values |

    ``step(actions)`` takes ``(B, N, 2)`` real numbers (``speed_turn``,
    ``velocity``) or ``(B, N)`` integers (``discrete``), and returns
    ``(obs, rewards, terminations, truncations, infos)``: ``obs`` float32
    ``(B, N, D)``, ``rewards`` float32 ``(B, N)``, ``terminations`` and
    ``truncations`` bool ``(B, N)``. Box values outside ``[-1, 1]`` are
    clipped; a wrong shape or dtype, NaN or inf, or a discrete value out of
    range in a live slot raises :class:`~auv_capture_env.env.actions.InvalidActionError`,
    as ``parallel_env`` does. The actions of slots that are not live (scrapped
    AUVs) are ignored, whatever they hold.

    Per agent slot, ``rewards``, ``terminations`` and ``truncations`` are
    those ``parallel_env`` returns for the agents it lists in that step (the
    agents live at its start, ``infos["active"]``): an agent terminates in the
    step it is scrapped or the mission ends (success, or fewer AUVs left than
    capture points), and is truncated when the world reaches ``max_steps``
    first. Slots already out before the step get reward 0 and ``False``
    twice. A scrapped AUV's observation row is frozen at its last value until
    its world resets (``infos["alive"]`` says which rows are live).

    ## Autoreset

    ``autoreset_mode="same_step"`` (the default; Gymnasium's ``AutoresetMode.SAME_STEP``): a world's
    episode ends when all its agents are done, ``infos["episode_done"][b]``.
    In that same ``step`` the world restarts, and ``obs[b]`` is the first
    observation of its next episode; the last observation of the ended
    episode is ``infos["final_observation"][b]`` and its
    :func:`~auv_capture_env.metrics.episode_metrics` dict is
    ``infos["final_metrics"][b]`` (``None`` for worlds that go on). Rewards,
    terminations, truncations and the other per-step infos of that world
    still describe the step that ended the episode. The other worlds are not
    touched.

    ``autoreset_mode="next_step"`` (Gymnasium's ``AutoresetMode.NEXT_STEP``):
    the step that ends a world's episode returns its last observation in
    ``obs[b]`` (``final_observation`` holds the same); the world restarts in
    the next ``step``, which ignores that world's actions and returns the
    first observation of its next episode with rewards 0, no termination or
    truncation and the infos of a reset (``infos["autoreset"][b]`` is true,
    ``active`` all false). Every episode is the same in both modes: the same
    seeds, observations, rewards and metrics.

    ## Infos

    Gymnasium 1.x's vector layout: a dict of arrays (``B`` first) with a
    ``(B,)`` bool mask ``"_" + key`` beside every key, nested dicts laid out
    the same way (``reward_parts``, ``final_metrics``; see
    :mod:`auv_capture_env.vector.infos`). The masks are all true except those
    of the ``final_*`` keys, which are ``episode_done``; the masks are
    read-only. These keys, in
    ``reset`` those marked *:

    | key | shape, dtype | meaning |
    |---|---|---|
    | ``alive`` * | (B, N) bool | slot is live in the returned ``obs`` (all ``True`` after a reset) |
    | ``active`` | (B, N) bool | slot was live at the start of the step (the agents ``parallel_env`` lists) |
    | ``episode_index`` * | (B,) int64 | index of the episode now running in each world (0 from ``reset(seed=...)``) |
    | ``episode_seed`` * | (B,) int64 | seed of that episode: ``parallel_env().reset(seed=s)`` replays it |
    | ``assigned_point`` * | (B, N) int64 | capture point of each AUV after the step, -1 for none |
    | ``reward_parts`` | dict of (B, N) float64 | the named reward parts, as ``parallel_env``'s ``infos[agent]["reward_parts"]`` |
    | ``collided`` | (B, N) bool | scrapped in this step |
    | ``collision_kind`` | (B, N) int8 | kind code of this step's collision, names in :attr:`collision_kinds` |
    | ``occupied`` | (B, N) bool | holds its assigned point |
    | ``distance_to_point`` | (B, N) float64 | distance to the assigned point |
    | ``episode_done`` | (B,) bool | the world's episode ended in this step (and the world was reset) |
    | ``episode_terminated`` | (B,) bool | ended by success or failure |
    | ``episode_truncated`` | (B,) bool | ended by ``max_steps`` |
    | ``final_observation`` | (B, N, D) float32 | last observation of the ended episode (valid where ``episode_done``) |
    | ``final_metrics`` | dict of (B, ...) arrays | the ``episode_metrics`` of the ended episode, one array per key (-1 or inf where the dict says ``None``; valid where ``episode_done``); :func:`~auv_capture_env.vector.infos.final_metrics_of` gives the dicts |
    | ``final_episode_seed`` | (B,) int64 | seed of the ended episode (valid where ``episode_done``) |
    | ``autoreset`` | (B,) bool | the world restarted in this step instead of stepping (``next_step`` mode only) |

    ## Version history

    * ``auv_capture_vector_v2``: the infos in Gymnasium's vector layout (a
      ``_key`` mask per key; ``final_metrics`` a dict of arrays instead of an
      object array of dicts). The same episodes as v1.
    * ``auv_capture_vector_v1``: the first vector env.

    ## Seeding

    Episode ``k`` of world ``b`` is seeded with ``(seed + b + k * B) mod
    2**62``: after ``reset(seed=s)``, world ``b`` runs the episode of
    ``parallel_env`` reset with ``seed=s + b``, then, after its autoreset, the
    one of ``s + b + B``, and so on, so every episode of every world has its
    own seed and is reproducible alone (``infos["episode_seed"]``). The
    modulus is one past the largest seed ``reset`` accepts (``MAX_SEED =
    2**62 - 1``): seeds that would pass it wrap around to 0, 1, ..., so an
    episode seed can always be handed to ``reset``, whatever the first seed.
    ``reset()`` without a
    seed starts the next episode of every world in the same sequence (or
    draws ``s`` from entropy on the first reset). Each world's stream is
    the one Gymnasium's ``seeding.np_random(seed)`` gives (the generator
    ``np.random.default_rng(seed)`` makes), as in ``parallel_env``. The batch
    keeps the worlds' streams in a :class:`~auv_capture_env.core.random.BatchedGenerator`,
    which hands world ``b``'s numbers to row ``b`` of each draw of the core
    and restarts a world's stream at each episode without building a new
    generator. With the compiled kernels the streams are PCG64 states in one
    array, drawn for all worlds in one compiled loop with numpy's arithmetic;
    without them, normal numbers drawn during steps (random-walk obstacles or
    target, sonar and current noise) are drawn ahead in blocks of
    ``normal_buffer`` per world, so the step has no loop over worlds. Either
    way the numbers are the ones the lone env would draw, in the same order.

    Args:
        num_envs: Number of worlds B.
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        scenario: A shipped scenario name or a YAML file (not with ``config``).
        normal_buffer: Normal numbers drawn ahead per world when the kernels
            are off (``0``: draw them call by call); unused with them.
        autoreset_mode: ``"same_step"`` or ``"next_step"`` (see Autoreset).
        threads: Threads for the compiled kernels that loop over the worlds
            (sonar, swept contacts, records, observations) when B is at
            least :data:`~auv_capture_env.core.jit.MIN_PARALLEL_WORLDS`; 1
            (the default) runs everything on the calling thread. Every
            result is the same for any count. numba's thread pool starts at
            the first threaded step, with the ``workqueue`` layer unless
            ``NUMBA_THREADING_LAYER`` says otherwise (see
            :mod:`auv_capture_env.core.jit`: its threads sleep between calls,
            so another busy process does not make them spin). With
            ``NUMBA_THREADING_LAYER=omp`` (GNU libgomp) a process forked
            after that cannot start threads itself, and runs the kernels on
            one thread (with a warning).
        **sections: Config sections merged over ``config`` or the scenario.

    Raises:
        ValueError: ``num_envs``, ``autoreset_mode`` or ``threads`` is not
            valid (``threads`` is an int from 1 to numba's
            ``NUMBA_NUM_THREADS``; 1 when the kernels are off), or the batch
            is too large (:func:`~auv_capture_env.vector.limits.check_batch`,
            checked before anything is allocated).
    """

    metadata: ClassVar[dict[str, Any]] = {"name": "auv_capture_vector_v2", "autoreset_modes": AUTORESET_MODES}
    #: Names of the ``infos["collision_kind"]`` codes.
    collision_kinds: ClassVar[tuple[str, ...]] = COLLISION_KINDS
    #: Names of the ``infos["reward_parts"]`` entries.
    reward_part_names: ClassVar[tuple[str, ...]] = REWARD_PARTS

    def __init__(
        self,
        num_envs: int,
        config: EnvConfig | Mapping[str, Any] | None = None,
        scenario: str | None = None,
        normal_buffer: int = 1024,
        autoreset_mode: str | Enum = "same_step",
        threads: int = 1,
        **sections: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        check_batch(num_envs)
        mode = getattr(autoreset_mode, "name", autoreset_mode)  # also Gymnasium's AutoresetMode enum
        mode = mode.lower() if isinstance(mode, str) else mode
        if mode not in AUTORESET_MODES:
            raise ValueError(f"autoreset_mode must be one of {AUTORESET_MODES}, got {autoreset_mode!r}")
        #: ``"same_step"`` or ``"next_step"`` (see Autoreset).
        self.autoreset_mode: str = mode
        jit.check_thread_count(threads)
        #: Threads of the kernels that loop over the worlds (see Args).
        self.threads: int = int(threads)
        cfg = resolve_config(config, scenario, **sections)
        check_batch(num_envs, cfg)
        self.config: EnvConfig = cfg
        self.num_envs = int(num_envs)
        self.num_agents = cfg.auv.count
        self.possible_agents = agent_names(self.num_agents)
        self._normal_buffer = int(normal_buffer)
        self._transition = transition = Transition(cfg)
        self._obs_builder = transition.observations
        self._decoder = transition.decoder
        self.observation_spec = self._obs_builder.layout
        self.state_spec = self._obs_builder.state_layout
        b, n = self.num_envs, self.num_agents
        #: Names of the grid channels (empty when ``grid.enabled`` is false).
        self.grid_channels: tuple[str, ...] = () if transition.grids is None else transition.grids.channels
        self.single_observation_space: spaces.Space = agent_observation_space(transition)
        self.single_action_space = self._decoder.space
        self.observation_space: spaces.Space = batched_space(self.single_observation_space, (b, n))
        self.action_space: spaces.Space = batched_space(self.single_action_space, (b, n))
        self._batch: Batch | None = None
        self._metrics_layout: dict[str, Any] = {}
        self._no_metrics: dict[str, Any] = {}
        self._every = read_only(np.ones(b, dtype=bool))  # the mask of the keys every world holds
        self._base_seed: int | None = None
        self._episode = np.zeros(b, dtype=np.int64)
        self._seeds = np.zeros(b, dtype=np.int64)
        self._world_index = np.arange(b, dtype=np.int64)
        # One generator per world for the env's life, restarted per episode as the generator
        # parallel_env.reset(seed=s) makes (Gymnasium's seeding.np_random(s) is
        # Generator(PCG64(SeedSequence(s))), the same as default_rng(s)).
        self._world_generators = [np.random.default_rng(0) for _ in range(b)]
        self._rng = BatchedGenerator(self._world_generators, buffer_size=self._normal_buffer)
        # next_step mode: worlds whose episode ended in the last step and restart in the next.
        self._pending = np.zeros(b, dtype=bool)

    # ------------------------------------------------------------ reset
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a new episode in every world.

        Args:
            seed: World ``b`` is seeded with ``seed + b``; ``None`` starts the
                next episode of every world (seeds ``+ B`` each time), or
                draws ``seed`` from entropy on the first reset.
            options: Accepted for API compatibility and ignored.

        Returns:
            ``(obs, infos)``: observations ``(B, N, D)`` float32 and the infos
            marked * in the class docstring.
        """
        check_reset_arguments(seed, options)
        if seed is not None:
            self._base_seed = int(seed)
            self._episode[:] = 0
        elif self._base_seed is None:
            self._base_seed = int(np.random.default_rng().integers(0, 2**31))
            self._episode[:] = 0
        else:
            self._episode += 1
        self._seeds = episode_seeds(self._base_seed, self._world_index, self._episode, self.num_envs)
        rng = self._rng
        rng.reseed_rows(self._world_index, self._seeds)
        with jit.threads(self.threads):
            batch = self._batch = self._transition.reset(rng.take(self._world_index), self.num_envs)
        rng.refill_rows(self._world_index)
        self._pending[:] = False
        if not self._metrics_layout:  # the (B, ...) shapes and dtypes of infos["final_metrics"]
            self._metrics_layout = episode_metrics_columns(
                batch.world, self._world_index, self._every, np.full(self.num_envs, -1, dtype=np.int64)
            )
            self._no_metrics = zeros_like_layout(self._metrics_layout)
        return self._observation(batch.obs, batch.grid), self._reset_infos(batch)

    @staticmethod
    def _observation(vectors: np.ndarray, grid: np.ndarray | None) -> Any:
        """A copy of the observations: the vectors, or ``{"vector": ..., "grid": ...}`` with the grid."""
        if grid is None:
            return vectors.copy()
        return {"vector": vectors.copy(), "grid": grid.copy()}

    # ------------------------------------------------------------- step
    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Advance every world by one step; restart the worlds whose episode ended.

        Args:
            actions: ``(B, N, 2)`` real numbers, or ``(B, N)`` integers in
                ``discrete`` mode; slots that are not live are ignored.

        Returns:
            ``(obs, rewards, terminations, truncations, infos)`` as described
            in the class docstring.

        Raises:
            RuntimeError: Before :meth:`reset`.
            InvalidActionError: Wrong shape or dtype, or a non-finite or out
                of range value in a live slot.
        """
        batch, rng = self._batch, self._rng
        if batch is None:
            raise RuntimeError("step() called before reset()")
        transition = self._transition
        pending = self._pending
        # next_step mode: the worlds that ended last step restart in this one instead of stepping.
        restarting = bool(np.logical_or.reduce(pending, axis=None))
        frozen = pending if restarting else None
        active = transition.active_slots(batch, frozen)  # their actions are ignored and their rewards are 0
        full = self._decoder.from_array(actions, active, bool(np.logical_and.reduce(active, axis=None)))
        with jit.threads(self.threads):
            out = transition.step(batch, full, active, rng, frozen)
        done = out.done
        metrics = self._no_metrics
        if out.final_metrics is not None:
            metrics = spread_rows(self._metrics_layout, np.flatnonzero(done), out.final_metrics)
        ended = masked(
            {
                "final_observation": out.obs if out.grid is None else {"vector": out.obs, "grid": out.grid},
                "final_metrics": metrics,
                "final_episode_seed": self._seeds.copy(),
            },
            done.copy(),
        )
        infos: dict[str, Any] = {
            "active": active,
            "reward_parts": parts_as_dict(out.parts),
            "collided": out.collided,
            "collision_kind": out.collision_kind,
            "occupied": out.occupied,
            "distance_to_point": out.distance_to_point,
            "assigned_point": out.assigned_point,
            "episode_done": done,
            "episode_terminated": out.terminated,
            "episode_truncated": out.truncated,
        }
        restart = done if self.autoreset_mode == "same_step" else pending
        if np.logical_or.reduce(restart, axis=None):
            self._restart(np.flatnonzero(restart))  # new arrays in batch.obs and batch.grid
        else:  # the batch keeps its own copy: the caller may write into final_observation
            batch.obs = batch.obs.copy()
            if batch.grid is not None:
                batch.grid = batch.grid.copy()
        if self.autoreset_mode == "next_step":
            infos["autoreset"] = pending.copy()
            if restarting:  # the restarted worlds report their reset, as parallel_env.reset does
                for key, value in reset_report(batch.world, pending).items():
                    infos[key][pending] = value
            self._pending = done.copy()
        infos["alive"] = batch.world.auvs.alive.copy()
        infos["episode_index"] = self._episode.copy()
        infos["episode_seed"] = self._seeds.copy()
        infos = {**masked(infos, self._every), **ended}
        rewards = out.rewards.astype(np.float32)
        return self._observation(batch.obs, batch.grid), rewards, out.terminations, out.truncations, infos

    def restart_worlds(self, rows: Any) -> tuple[Any, dict[str, Any]]:
        """Start the next episode of worlds ``rows`` now, as an autoreset would; the others are untouched.

        For callers that reset ended worlds themselves (TorchRL's ``_reset``
        mask): with ``autoreset_mode="next_step"``, restarting the worlds that
        ended in the last step here means the next ``step`` steps them
        instead of restarting them. Their seeds go on as in Seeding.

        Args:
            rows: Indices of the worlds to restart (any integer array-like; may be empty).

        Returns:
            ``(obs, infos)`` of every world, as :meth:`reset` gives them (the
            rows not restarted hold their current values).

        Raises:
            RuntimeError: Before :meth:`reset`.
            IndexError: An index outside ``0..B-1``.
        """
        batch = self._batch
        if batch is None:
            raise RuntimeError("restart_worlds() called before reset()")
        rows = np.unique(np.asarray(rows, dtype=np.int64).reshape(-1))
        if len(rows) and (rows[0] < 0 or rows[-1] >= self.num_envs):
            raise IndexError(f"world indices must be in 0..{self.num_envs - 1}, got {rows.tolist()}")
        if len(rows):
            self._restart(rows)
            self._pending[rows] = False
        return self._observation(batch.obs, batch.grid), self._reset_infos(batch)

    def _reset_infos(self, batch: Batch) -> dict[str, Any]:
        """The infos of a reset (the keys marked * in the class docstring), every world's."""
        infos = {
            "alive": batch.world.auvs.alive.copy(),
            "episode_index": self._episode.copy(),
            "episode_seed": self._seeds.copy(),
            "assigned_point": reset_report(batch.world)["assigned_point"],
        }
        return masked(infos, self._every)

    def _restart(self, rows: np.ndarray) -> None:
        """Start the next episode of worlds ``rows`` in place (seeds ``+ B``, fresh generators)."""
        batch, rng = self._batch, self._rng
        assert batch is not None and self._base_seed is not None
        self._episode[rows] += 1
        self._seeds[rows] = episode_seeds(self._base_seed, rows, self._episode, self.num_envs)
        rng.reseed_rows(rows, self._seeds[rows])
        with jit.threads(self.threads):
            self._transition.restart(batch, rows, rng.take(rows))
        rng.refill_rows(rows)

    # ---------------------------------------------------------- extras
    def state(self) -> np.ndarray:
        """Global state vectors ``(B, S)`` float32 (layout :attr:`state_spec`), for centralized critics."""
        if self._batch is None:
            raise RuntimeError("state() called before reset()")
        return self._obs_builder.global_state(self._batch.world, *self._batch.true_current)

    @property
    def world_state(self) -> WorldState:
        """The core's state of the B worlds; read it, do not modify it."""
        if self._batch is None:
            raise RuntimeError("world_state read before reset()")
        return self._batch.world

    def state_nbytes(self) -> int:
        """Bytes of the arrays of the world state (all B worlds)."""
        return self.world_state.nbytes

    def as_gymnasium_vector(self) -> AUVCaptureGymVectorEnv:
        """This env behind Gymnasium's ``VectorEnv`` interface (each sub-env one world, obs ``(N, D)``)."""
        from auv_capture_env.vector.gym import AUVCaptureGymVectorEnv

        return AUVCaptureGymVectorEnv(self)

    def close(self) -> None:
        """Nothing to release (no renderer); for API symmetry."""

    def __repr__(self) -> str:
        return f"AUVCaptureVectorEnv(num_envs={self.num_envs}, num_agents={self.num_agents})"
