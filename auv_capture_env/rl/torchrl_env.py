"""``AUVCaptureTorchRLEnv``: B worlds of the vector env as one TorchRL env with ``batch_size=[B]``.

TorchRL's ``PettingZooWrapper`` steps one ``parallel_env`` world per
wrapper, and BenchMARL batches such wrappers in a ``SerialEnv``: one Python
world at a time. This env is a TorchRL ``EnvBase`` over
:class:`~auv_capture_env.vector.AUVCaptureVectorEnv`, as TorchRL's
``VmasEnv`` is over VMAS: every call steps all B worlds as whole arrays.
Importing this module imports torch and torchrl (``import
auv_capture_env`` never does).

Keys (``B`` worlds, ``N`` AUVs, ``D`` observation size), with one agent
group, ``auv`` (what TorchRL's ``PettingZooWrapper`` names the agents
``auv_0``, ``auv_1``, ...; ``group_map`` lists them):

| key | shape, dtype | meaning |
|---|---|---|
| ``("auv", "observation")`` | (B, N, D) float32 | each AUV's observation vector |
| ``("auv", "action")`` | (B, N, 2) float32 in [-1, 1], or (B, N) int64 | its action (``discrete``: categorical of 15) |
| ``("auv", "reward")`` | (B, N, 1) float32 | its reward |
| ``("auv", "mask")`` | (B, N) bool | the slot is live (a scrapped AUV's is false until its world restarts) |
| ``("auv", "info", "reward_parts")`` | (B, N, P) float32 | the named reward parts (``reward_part_names``) |
| ``("auv", "info", "collided")`` | (B, N) bool | scrapped in this step |
| ``("auv", "info", "collision_kind")`` | (B, N) int64 | its kind (names in ``collision_kinds``; 0 none) |
| ``("auv", "info", "occupied")`` | (B, N) bool | holds its assigned capture point |
| ``("auv", "info", "assigned_point")`` | (B, N) int64 | its capture point, -1 for none |
| ``("auv", "info", "distance_to_point")`` | (B, N) float32 | distance to it |
| ``"state"`` | (B, S) float32 | the global state (``return_state=True``), for centralized critics |
| ``"done"``, ``"terminated"``, ``"truncated"`` | (B, 1) bool | the world's episode ended (by success or failure; by ``max_steps``) |

The infos are those of ``parallel_env`` (its ``INFO_KEYS``), all zero after
a reset except ``assigned_point``. The done flags are the world's, as in ``VmasEnv`` (BenchMARL expands them
over the group). An AUV scrapped while its world goes on (more AUVs than
capture points) keeps its last observation, gets reward 0 and its actions
are ignored until the world restarts; ``("auv", "mask")`` says which slots
are live.

Autoreset the TorchRL way: the step that ends a world's episode returns its
last observation and ``done``; TorchRL (its collectors,
``step_and_maybe_reset``, ``rollout``) then calls ``reset`` with a ``"_reset"``
mask, which restarts those worlds alone (the vector env's
:meth:`~auv_capture_env.vector.AUVCaptureVectorEnv.restart_worlds`). The
seeds are the vector env's: after ``set_seed(s)`` world ``b`` runs the
episodes of ``parallel_env`` seeded ``s + b``, ``s + b + B``, ...

Arrays pass between numpy and torch without copies where the dtypes allow
(``torch.from_numpy`` on the vector env's fresh output arrays; actions are
read through ``Tensor.numpy()``), on the CPU; another ``device`` copies them
there.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from auv_capture_env.core.params import EnvConfig
from auv_capture_env.vector import AUVCaptureVectorEnv

__all__ = ["GROUP", "AUVCaptureTorchRLEnv"]

GROUP = "auv"
"""The agent group of the AUVs (as TorchRL's ``PettingZooWrapper`` groups ``auv_0``, ``auv_1``, ...)."""


class AUVCaptureTorchRLEnv(EnvBase):
    """TorchRL env of ``num_envs`` worlds stepped together (``batch_size=[num_envs]``); see the module docstring.

    Args:
        num_envs: Worlds B.
        scenario: A shipped scenario name or a YAML path (not with ``config``).
        config: An :class:`~auv_capture_env.core.params.EnvConfig` or a mapping.
        vector_env: An existing :class:`~auv_capture_env.vector.AUVCaptureVectorEnv`
            with ``autoreset_mode="next_step"`` to wrap (then give no config argument).
        return_state: Put the global state under ``"state"``.
        seed: Seed of the first reset (``None``: entropy, or :meth:`set_seed` later).
        device: Torch device of the tensors (the env itself runs on the CPU).
        threads: Threads of the vector env's world-loop kernels.
        **sections: Config sections merged on top, as in ``parallel_env``.

    Raises:
        ValueError: ``grid.enabled`` (only the vector observation is offered),
            a ``vector_env`` not in ``next_step`` mode, or ``vector_env`` with
            config arguments.

    Example:
        >>> from torchrl.envs.utils import check_env_specs
        >>> env = AUVCaptureTorchRLEnv(8, scenario="random_easy", seed=0)
        >>> check_env_specs(env)  # doctest: +SKIP
        >>> rollout = env.rollout(100, break_when_any_done=False)  # rollout.shape == (8, 100)
    """

    def __init__(
        self,
        num_envs: int = 1,
        *,
        scenario: str | None = None,
        config: EnvConfig | Mapping[str, Any] | None = None,
        vector_env: AUVCaptureVectorEnv | None = None,
        return_state: bool = True,
        seed: int | None = None,
        device: Any = "cpu",
        threads: int = 1,
        **sections: Any,
    ) -> None:
        if vector_env is None:
            vector_env = AUVCaptureVectorEnv(
                num_envs, config=config, scenario=scenario, autoreset_mode="next_step", threads=threads, **sections
            )
        elif config is not None or scenario is not None or sections:
            raise ValueError("give either vector_env= or the arguments to build one, not both")
        if vector_env.autoreset_mode != "next_step":
            raise ValueError("the vector env must have autoreset_mode='next_step' (TorchRL resets ended worlds itself)")
        if vector_env.config.grid.enabled:
            raise ValueError("AUVCaptureTorchRLEnv supports the vector observation only; leave grid.enabled off")
        super().__init__(batch_size=torch.Size([vector_env.num_envs]), device=device)
        self.vector_env = vector_env
        self.config: EnvConfig = vector_env.config
        self.return_state = return_state
        self.num_envs, self.num_agents = vector_env.num_envs, vector_env.num_agents
        #: TorchRL's group map: the one group and its agents' names.
        self.group_map: dict[str, list[str]] = {GROUP: list(vector_env.possible_agents)}
        self.reward_part_names: tuple[str, ...] = vector_env.reward_part_names
        self._on_cpu = torch.device(self.device).type == "cpu"
        self._seed: int | None = seed
        self._started = False
        self._make_specs()

    # ------------------------------------------------------------ specs
    def _make_specs(self) -> None:
        b, n = self.num_envs, self.num_agents
        venv, dev = self.vector_env, self.device
        box = venv.single_observation_space
        assert isinstance(box, spaces.Box)
        low = torch.as_tensor(np.broadcast_to(box.low, (b, n, *box.shape)).copy())
        high = torch.as_tensor(np.broadcast_to(box.high, (b, n, *box.shape)).copy())
        observation = Bounded(low, high, shape=(b, n, *box.shape), dtype=torch.float32, device=dev)
        flag = Categorical(n=2, shape=(b, n), dtype=torch.bool, device=dev)
        info = Composite(
            reward_parts=Unbounded(shape=(b, n, len(self.reward_part_names)), dtype=torch.float32, device=dev),
            collided=flag.clone(),
            collision_kind=Categorical(n=len(venv.collision_kinds), shape=(b, n), dtype=torch.int64, device=dev),
            occupied=flag.clone(),
            assigned_point=Unbounded(shape=(b, n), dtype=torch.int64, device=dev),
            distance_to_point=Unbounded(shape=(b, n), dtype=torch.float32, device=dev),
            shape=(b, n),
            device=dev,
        )
        group = Composite(observation=observation, mask=flag.clone(), info=info, shape=(b, n), device=dev)
        obs_spec = Composite({GROUP: group}, shape=(b,), device=dev)
        if self.return_state:
            size = venv.state_spec.size
            obs_spec["state"] = Unbounded(shape=(b, size), dtype=torch.float32, device=dev)
        self.observation_spec = obs_spec
        act = venv.single_action_space
        action: Any
        if isinstance(act, spaces.Discrete):
            action = Categorical(n=int(act.n), shape=(b, n), dtype=torch.int64, device=dev)
        else:
            action = Bounded(-1.0, 1.0, shape=(b, n, 2), dtype=torch.float32, device=dev)
        self.action_spec = Composite(
            {GROUP: Composite(action=action, shape=(b, n), device=dev)}, shape=(b,), device=dev
        )
        reward = Unbounded(shape=(b, n, 1), dtype=torch.float32, device=dev)
        self.reward_spec = Composite(
            {GROUP: Composite(reward=reward, shape=(b, n), device=dev)}, shape=(b,), device=dev
        )
        done = Categorical(n=2, shape=(b, 1), dtype=torch.bool, device=dev)
        self.done_spec = Composite(
            done=done.clone(), terminated=done.clone(), truncated=done.clone(), shape=(b,), device=dev
        )

    # ------------------------------------------------------------ helpers
    def _tensor(self, array: np.ndarray) -> torch.Tensor:
        """``array`` as a tensor: its memory on the CPU (no copy), copied to another device."""
        tensor = torch.from_numpy(array)
        return tensor if self._on_cpu else tensor.to(self.device)

    def _group(self, obs: np.ndarray, alive: np.ndarray, info: dict[str, np.ndarray]) -> dict[str, Any]:
        return {
            "observation": self._tensor(obs),
            "mask": self._tensor(alive),
            "info": {key: self._tensor(value) for key, value in info.items()},
        }

    def _output(self, group: dict[str, Any], done: np.ndarray, terminated: np.ndarray, truncated: np.ndarray) -> Any:
        b = self.num_envs
        out: dict[str, Any] = {
            GROUP: TensorDict(group, batch_size=(b, self.num_agents), device=self.device),
            "done": self._tensor(done.reshape(b, 1)),
            "terminated": self._tensor(terminated.reshape(b, 1)),
            "truncated": self._tensor(truncated.reshape(b, 1)),
        }
        if self.return_state:
            out["state"] = self._tensor(self.vector_env.state())
        return TensorDict(out, batch_size=self.batch_size, device=self.device)

    # ------------------------------------------------------------ EnvBase
    def _set_seed(self, seed: int | None) -> None:
        """The next reset without a ``"_reset"`` mask restarts every world from ``seed`` (see the module docstring)."""
        self._seed = seed

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        del kwargs
        venv = self.vector_env
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if self._started and mask is not None:
            obs, infos = venv.restart_worlds(np.flatnonzero(mask.reshape(-1).cpu().numpy()))
        else:
            obs, infos = venv.reset(seed=self._seed)
            self._seed, self._started = None, True
        b, n = self.num_envs, self.num_agents
        info = {
            "reward_parts": np.zeros((b, n, len(self.reward_part_names)), np.float32),
            "collided": np.zeros((b, n), dtype=bool),
            "collision_kind": np.zeros((b, n), dtype=np.int64),
            "occupied": np.zeros((b, n), dtype=bool),
            "assigned_point": infos["assigned_point"],
            "distance_to_point": np.zeros((b, n), dtype=np.float32),
        }
        group = self._group(obs, infos["alive"], info)
        no = np.zeros(b, dtype=bool)
        return self._output(group, no, no, no)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get((GROUP, "action"))
        actions = action.detach().cpu().numpy()  # a view of the tensor's memory on the CPU
        obs, rewards, _terms, _truncs, infos = self.vector_env.step(actions)
        parts = infos["reward_parts"]
        info = {
            "reward_parts": np.stack([parts[name] for name in self.reward_part_names], axis=-1).astype(np.float32),
            "collided": infos["collided"],
            "collision_kind": infos["collision_kind"].astype(np.int64),
            "occupied": infos["occupied"],
            "assigned_point": infos["assigned_point"],
            "distance_to_point": infos["distance_to_point"].astype(np.float32),
        }
        group = self._group(obs, infos["alive"], info)
        group["reward"] = self._tensor(rewards).unsqueeze(-1)
        return self._output(group, infos["episode_done"], infos["episode_terminated"], infos["episode_truncated"])

    def close(self, *, raise_if_closed: bool = True) -> None:
        """Close the vector env and the TorchRL env."""
        self.vector_env.close()
        super().close(raise_if_closed=raise_if_closed)
