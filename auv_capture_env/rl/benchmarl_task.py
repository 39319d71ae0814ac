"""The env as a BenchMARL task: MAPPO, IPPO, MASAC (and BenchMARL's other algorithms) on any scenario.

BenchMARL (tested with ``benchmarl==1.5.2``, ``torchrl==0.11.1``,
``tensordict==0.11.0``) builds its experiments from a
:class:`benchmarl.environments.TaskClass`; this module gives two for
``auv_capture_v1``:

* :func:`auv_capture_batched_task` (:class:`AUVCaptureBatchedTaskClass`):
  one :class:`~auv_capture_env.rl.torchrl_env.AUVCaptureTorchRLEnv` of B
  worlds (BenchMARL's ``n_envs_per_worker``), stepped as whole arrays, as
  BenchMARL runs VMAS; what ``baselines/train_benchmarl.py`` uses;
* :func:`auv_capture_task` (:class:`AUVCaptureTaskClass`): one
  ``parallel_env`` per TorchRL ``PettingZooWrapper``, unmodified, which
  BenchMARL steps one world after another in a ``SerialEnv``.

Both give the same keys, group (``auv``), specs, infos and global state.
Importing this module imports torch, torchrl and benchmarl, so ``import
auv_capture_env`` never does: import it explicitly.

>>> from benchmarl.algorithms import MappoConfig
>>> from benchmarl.experiment import Experiment, ExperimentConfig
>>> from benchmarl.models import MlpConfig
>>> from auv_capture_env.rl.benchmarl_task import auv_capture_task
>>> task = auv_capture_task("paper_dynamic_current", max_steps=200)
>>> experiment = Experiment(  # doctest: +SKIP
...     task=task,
...     algorithm_config=MappoConfig.get_from_yaml(),
...     model_config=MlpConfig.get_from_yaml(),
...     critic_model_config=MlpConfig.get_from_yaml(),
...     seed=0,
...     config=ExperimentConfig.get_from_yaml(),
... )
>>> experiment.run()  # doctest: +SKIP

Task config (the ``config`` dict of :class:`AUVCaptureTaskClass`; see
:class:`TaskConfig`):

* ``scenario``: a shipped scenario name or a YAML path (``None``: the default config);
* ``sections``: config sections merged over the scenario, e.g. ``{"auv": {"count": 6}}``;
* ``max_steps``: episode length (``None``: the scenario's);
* ``return_state``: give the env's global :meth:`state` to centralized critics (MAPPO, MASAC);
* ``use_mask`` / ``done_on_any``: passed to ``PettingZooWrapper`` (see below);
* ``render``: let BenchMARL render evaluation episodes (matplotlib frames; slow);
* ``threads``: threads of the batched env's world-loop kernels (batched task only).

The batched task ignores ``use_mask`` and ``done_on_any``: a world's episode
ends when the env ends it (success, failure, ``max_steps``), an AUV
scrapped before then keeps its last observation with reward 0 (its actions
ignored) until its world restarts, and ``("auv", "mask")`` says which slots
are live. It does not render.

Actions: BenchMARL asks for continuous or discrete actions by algorithm;
continuous runs use the scenario's ``action_mode`` (``speed_turn`` unless it
says ``velocity``), discrete runs use ``action_mode="discrete"``
(``Discrete(15)``).

Known limit: BenchMARL's losses do not read TorchRL's agent ``mask``. The
default (``use_mask=False``, ``done_on_any=True``) therefore resets a world
at its first collision. With 4 AUVs for 4 points that is the env's own end
(the mission has failed); with more AUVs than points it cuts episodes the
env would continue. ``use_mask=True, done_on_any=False`` keeps them going
(departed AUVs then show zero observations, zero rewards and ``done``, which
BenchMARL trains on as if they were agents).
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import torch
from benchmarl.environments import Task, TaskClass
from benchmarl.environments.pettingzoo.common import PettingZooClass
from tensordict import TensorDictBase
from torchrl.data import Composite
from torchrl.envs import EnvBase
from torchrl.envs.libs.pettingzoo import PettingZooWrapper

from auv_capture_env import auv_capture_v1
from auv_capture_env.core import jit
from auv_capture_env.env.contract import resolve_config
from auv_capture_env.env.infos import REWARD_PARTS

__all__ = [
    "AUVCaptureBatchedTask",
    "AUVCaptureBatchedTaskClass",
    "AUVCaptureTask",
    "AUVCaptureTaskClass",
    "TaskConfig",
    "auv_capture_batched_task",
    "auv_capture_task",
]

GROUP = "auv"
"""BenchMARL group of the AUVs (TorchRL groups agents named ``auv_0``, ``auv_1``, ... as ``auv``)."""

_CONTINUOUS_MODES = ("speed_turn", "velocity")


@dataclass
class TaskConfig:
    """The task's config, with its defaults (checked by :meth:`AUVCaptureTaskClass.env_kwargs`).

    Attributes:
        scenario: Shipped scenario name or YAML path; ``None`` for the default config.
        sections: Config sections merged over the scenario (``parallel_env``'s keyword sections).
        max_steps: Episode length; ``None`` keeps the scenario's.
        return_state: Give the env's global state to centralized critics.
        use_mask: TorchRL's ``use_mask`` (an agent mask; BenchMARL's losses do not read it).
        done_on_any: TorchRL's ``done_on_any`` (reset a world when any AUV is done).
        render: Let BenchMARL render evaluation episodes (``render_mode="rgb_array"``).
        threads: Threads of the batched env's world-loop kernels (the batched task only).
    """

    scenario: str | None = None
    sections: dict[str, Any] = field(default_factory=dict)
    max_steps: int | None = None
    return_state: bool = True
    use_mask: bool = False
    done_on_any: bool = True
    render: bool = False
    threads: int = 1


class AUVCaptureTaskClass(PettingZooClass):
    """BenchMARL's task class for ``auv_capture_v1`` (specs read as for BenchMARL's PettingZoo tasks).

    Each env the task's factory builds gets its own seed (``seed``, ``seed + 1``,
    ...), so the worlds of BenchMARL's serial or parallel batch start from
    different layouts.
    """

    def task_config(self) -> TaskConfig:
        """The config as a :class:`TaskConfig` (unknown keys raise ``TypeError``)."""
        return TaskConfig(**(self.config or {}))

    def env_kwargs(self, continuous_actions: bool = True) -> dict[str, Any]:
        """Keyword arguments of ``auv_capture_v1.parallel_env`` for this task.

        Args:
            continuous_actions: Keep a continuous ``action_mode`` (``speed_turn`` by
                default); ``False`` uses ``action_mode="discrete"``.

        Raises:
            TypeError: An unknown task config key.
            auv_capture_env.core.params.ConfigError: An invalid env config.
        """
        cfg = self.task_config()
        kwargs: dict[str, Any] = copy.deepcopy(dict(cfg.sections))
        if cfg.scenario is not None:
            kwargs["scenario"] = cfg.scenario
        if cfg.max_steps is not None:
            kwargs["max_steps"] = cfg.max_steps
        mode = resolve_config(**kwargs).action_mode  # validates the config once, here
        if not continuous_actions:
            kwargs["action_mode"] = "discrete"
        elif mode not in _CONTINUOUS_MODES:
            kwargs["action_mode"] = "speed_turn"
        return kwargs

    def get_env_fun(
        self,
        num_envs: int,
        continuous_actions: bool,
        seed: int | None,
        device: Any,
    ) -> Callable[[], EnvBase]:
        """A factory of TorchRL envs; BenchMARL batches them (``num_envs`` is not used here).

        Args:
            num_envs: Ignored: BenchMARL wraps an unbatched env in a ``SerialEnv``/``ParallelEnv``.
            continuous_actions: Continuous (``speed_turn``/``velocity``) or discrete actions.
            seed: Seed of the first env; the k-th env built gets ``seed + k``.
            device: TorchRL device of the env.
        """
        del num_envs
        cfg = self.task_config()
        kwargs = self.env_kwargs(continuous_actions)
        render_mode = "rgb_array" if cfg.render else None
        counter = itertools.count()

        def make() -> EnvBase:
            k = next(counter)
            return PettingZooWrapper(
                env=auv_capture_v1.parallel_env(render_mode=render_mode, **kwargs),
                categorical_actions=True,
                use_mask=cfg.use_mask,
                done_on_any=cfg.done_on_any,
                return_state=cfg.return_state,
                seed=None if seed is None else seed + k,
                device=device,
            )

        return make

    def supports_continuous_actions(self) -> bool:
        """Continuous actions: ``speed_turn`` or ``velocity``."""
        return True

    def supports_discrete_actions(self) -> bool:
        """Discrete actions: ``action_mode="discrete"``."""
        return True

    def has_state(self) -> bool:
        """Whether the env gives BenchMARL its global state (``return_state``)."""
        return self.task_config().return_state

    def has_render(self, env: EnvBase) -> bool:
        """Whether BenchMARL should render evaluation episodes (``render``)."""
        del env
        return self.task_config().render

    def max_steps(self, env: EnvBase) -> int:
        """The episode length (BenchMARL's evaluation rollouts stop there)."""
        del env
        return resolve_config(**self.env_kwargs()).max_steps

    @staticmethod
    def env_name() -> str:
        """The environment's name in BenchMARL's logs and folders."""
        return "auv_capture"

    @staticmethod
    def log_info(batch: TensorDictBase) -> dict[str, float]:
        """Per collected batch: share of ended episodes that succeeded, collisions per episode.

        Args:
            batch: A batch collected by BenchMARL (``(..., T)``, the env's keys).
        """
        nxt = batch.get("next")
        if (GROUP, "info", "reward_parts") not in nxt.keys(include_nested=True):
            return {}
        done = nxt.get("done").squeeze(-1)
        episodes = int(done.sum())
        if episodes == 0:
            return {}
        parts = nxt.get((GROUP, "info", "reward_parts"))
        success = (parts[..., REWARD_PARTS.index("success")] > 0).any(-1) & done
        collided = nxt.get((GROUP, "info", "collided")).to(torch.float32).sum()
        return {
            "collection/auv_capture/success_rate": float(success.sum()) / episodes,
            "collection/auv_capture/collisions_per_episode": float(collided) / episodes,
        }


class AUVCaptureTask(Task):
    """BenchMARL's task enum for the env: one task, the scenario is in the config."""

    AUV_CAPTURE = None

    @staticmethod
    def associated_class() -> type[AUVCaptureTaskClass]:
        """The task class."""
        return AUVCaptureTaskClass

    def get_from_yaml(self, path: str | None = None) -> TaskClass:
        """The task with the default config, or with the config of a YAML file of :class:`TaskConfig` keys.

        Args:
            path: YAML file with task config keys (``scenario``, ``sections``, ...); ``None``
                for the defaults (BenchMARL ships no YAML for this task).
        """
        return _task_from_yaml(self, path)


class AUVCaptureBatchedTaskClass(AUVCaptureTaskClass):
    """BenchMARL's task class on :class:`~auv_capture_env.rl.torchrl_env.AUVCaptureTorchRLEnv` (B worlds in one env).

    BenchMARL sees an env with ``batch_size=[B]`` and uses it as it is (as
    for VMAS): ``B`` is its ``n_envs_per_worker`` for training and
    ``evaluation_episodes`` for evaluation. The worlds of one env are seeded
    ``seed``, ``seed + 1``, ... (then ``+ B`` per episode).
    """

    def get_env_fun(
        self,
        num_envs: int,
        continuous_actions: bool,
        seed: int | None,
        device: Any,
    ) -> Callable[[], EnvBase]:
        """A factory of batched TorchRL envs of ``num_envs`` worlds.

        Args:
            num_envs: Worlds B of each env.
            continuous_actions: Continuous (``speed_turn``/``velocity``) or discrete actions.
            seed: Seed of the first reset (world ``b`` gets ``seed + b``).
            device: TorchRL device of the env's tensors.
        """
        from auv_capture_env.rl.torchrl_env import AUVCaptureTorchRLEnv

        cfg = self.task_config()
        kwargs = self.env_kwargs(continuous_actions)

        def make() -> EnvBase:
            return AUVCaptureTorchRLEnv(
                num_envs, return_state=cfg.return_state, seed=seed, device=device, threads=cfg.threads, **kwargs
            )

        return make

    def has_render(self, env: EnvBase) -> bool:
        """The batched env does not render."""
        del env
        return False

    # BenchMARL reads a vectorized env's specs without the batch dimension (as for VMAS); the
    # PettingZoo task's selection of keys applies to them unchanged.
    def observation_spec(self, env: EnvBase) -> Composite:
        """The groups' ``observation`` specs, without the worlds' dimension."""
        return super().observation_spec(_Unbatched(env))

    def info_spec(self, env: EnvBase) -> Composite | None:
        """The groups' ``info`` specs, without the worlds' dimension."""
        return super().info_spec(_Unbatched(env))

    def state_spec(self, env: EnvBase) -> Composite | None:
        """The global state's spec, without the worlds' dimension (``None`` without ``return_state``)."""
        return super().state_spec(_Unbatched(env))

    def action_mask_spec(self, env: EnvBase) -> Composite | None:
        """``None``: every action is allowed."""
        return super().action_mask_spec(_Unbatched(env))

    def action_spec(self, env: EnvBase) -> Composite:
        """The groups' action specs, without the worlds' dimension."""
        return super().action_spec(_Unbatched(env))


class _Unbatched:
    """The attributes of a batched env that BenchMARL's PettingZoo spec readers use, without the batch dimension."""

    def __init__(self, env: EnvBase) -> None:
        self.observation_spec = env.full_observation_spec_unbatched
        self.full_action_spec = env.full_action_spec_unbatched
        self.group_map = env.group_map


class AUVCaptureBatchedTask(Task):
    """BenchMARL's task enum for the batched env: one task, the scenario is in the config."""

    AUV_CAPTURE_BATCHED = None

    @staticmethod
    def associated_class() -> type[AUVCaptureBatchedTaskClass]:
        """The task class."""
        return AUVCaptureBatchedTaskClass

    def get_from_yaml(self, path: str | None = None) -> TaskClass:
        """The task with the default config, or with the config of a YAML file of :class:`TaskConfig` keys."""
        return _task_from_yaml(self, path)


def _task_from_yaml(member: Task, path: str | None) -> TaskClass:
    """``member``'s task with the defaults (``path`` None) or the :class:`TaskConfig` keys of a YAML file."""
    if path is None:
        return member.get_task(config={})
    import yaml

    with open(path, encoding="utf-8") as handle:
        data = yaml.safe_load(handle) or {}
    return member.get_task(config=dict(data))


def auv_capture_task(
    scenario: str | None = None,
    *,
    max_steps: int | None = None,
    use_mask: bool = False,
    done_on_any: bool = True,
    return_state: bool = True,
    render: bool = False,
    **sections: Any,
) -> AUVCaptureTaskClass:
    """A BenchMARL task on a scenario, with config sections merged over it.

    Args:
        scenario: Shipped scenario name or YAML path; ``None`` for the default config.
        max_steps: Episode length; ``None`` keeps the scenario's.
        use_mask: TorchRL's ``use_mask``.
        done_on_any: TorchRL's ``done_on_any``.
        return_state: Give the env's global state to centralized critics.
        render: Let BenchMARL render evaluation episodes.
        **sections: Env config sections, e.g. ``auv={"count": 6}``.

    Raises:
        auv_capture_env.core.params.ConfigError: An invalid env config (checked here, not at the first env).
    """
    config: dict[str, Any] = {
        "scenario": scenario,
        "sections": _plain(sections),
        "max_steps": max_steps,
        "use_mask": use_mask,
        "done_on_any": done_on_any,
        "return_state": return_state,
        "render": render,
    }
    member: Any = AUVCaptureTask.AUV_CAPTURE  # an enum member (mypy sees the None of its definition)
    task = member.get_task(config=config)
    assert isinstance(task, AUVCaptureTaskClass)
    task.env_kwargs()  # validates the env config now
    return task


def _plain(value: Any) -> Any:
    """Mappings as plain dicts (BenchMARL pickles and logs the task config)."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def auv_capture_batched_task(
    scenario: str | None = None,
    *,
    max_steps: int | None = None,
    return_state: bool = True,
    threads: int = 1,
    **sections: Any,
) -> AUVCaptureBatchedTaskClass:
    """A BenchMARL task on a scenario whose envs step B worlds at once (:class:`AUVCaptureBatchedTaskClass`).

    Args:
        scenario: Shipped scenario name or YAML path; ``None`` for the default config.
        max_steps: Episode length; ``None`` keeps the scenario's.
        return_state: Give the env's global state to centralized critics.
        threads: Threads of the env's world-loop kernels.
        **sections: Env config sections, e.g. ``auv={"count": 6}``.

    Raises:
        auv_capture_env.core.params.ConfigError: An invalid env config (checked here, not at the first env).
        ValueError: ``threads`` is not valid, or ``grid.enabled`` (the batched env offers the vector observation).
    """
    jit.check_thread_count(threads)
    config: dict[str, Any] = {
        "scenario": scenario,
        "sections": _plain(sections),
        "max_steps": max_steps,
        "return_state": return_state,
        "threads": threads,
    }
    member: Any = AUVCaptureBatchedTask.AUV_CAPTURE_BATCHED
    task = member.get_task(config=config)
    assert isinstance(task, AUVCaptureBatchedTaskClass)
    if resolve_config(**task.env_kwargs()).grid.enabled:
        raise ValueError("the batched task supports the vector observation only; leave grid.enabled off")
    return task
