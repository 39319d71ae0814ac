"""The env as an RLlib ``MultiAgentEnv`` (the ``ray`` extra): a native adapter, not ``ParallelPettingZooEnv``.

RLlib ships ``ray.rllib.env.wrappers.pettingzoo_env.ParallelPettingZooEnv``
for PettingZoo parallel envs. It is not used here because it cannot end an
episode in which an AUV is scrapped on the last step: it sets
``terminateds["__all__"] = all(terminateds.values())`` and
``truncateds["__all__"] = all(truncateds.values())`` over the agents of that
step. With fewer capture points than AUVs a scrapped AUV does not end the
mission; if one collides on the step that hits ``max_steps``, it is
terminated and the others truncated (PettingZoo keeps the two apart), so
neither ``__all__`` is set although the parallel env has no agents left;
RLlib then steps a finished episode and the env raises ``RuntimeError``
(``tests/test_ray_env.py`` shows it). The wrapper also never updates
``agents`` as AUVs are scrapped, and resets the env without a seed when it
is built. (With as many points as AUVs, the default, the first collision
fails the mission and every AUV terminates, which the wrapper handles.)

:class:`AUVCaptureRLlibEnv` ends the episode when the parallel env says so
(``env.agents`` empty): ``__all__`` is terminated when the mission ended
(success or failure) and truncated when ``max_steps`` ran out. A scrapped
AUV gets its last observation, reward and ``terminated=True`` on the step it
collides and is absent afterwards, which is how RLlib's multi-agent episodes
expect an agent to leave. ``agents`` follows the live AUVs.

Importing this module imports ray; ``import auv_capture_env`` does not.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ray.rllib.env.multi_agent_env import MultiAgentEnv

from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.params import EnvConfig
from auv_capture_env.env.parallel_env import AUVCaptureEnv

__all__ = [
    "ENV_NAME",
    "SHARED",
    "AUVCaptureRLlibEnv",
    "make_rllib_env",
    "per_agent_mapping",
    "register_rllib_env",
    "shared_mapping",
]

ENV_NAME = "auv_capture_rllib"
"""The name :func:`register_rllib_env` registers with ``ray.tune``."""

SHARED = "shared"
"""Module id of the policy shared by all AUVs."""


class AUVCaptureRLlibEnv(MultiAgentEnv):
    """One parallel env as an RLlib multi-agent env (agents ``auv_0 .. auv_{N-1}``).

    Args:
        config: An :class:`~auv_capture_env.core.params.EnvConfig`, or a
            mapping with ``scenario`` (name or YAML path, optional) and
            ``overrides`` (nested config sections, optional), the form RLlib's
            ``env_config`` passes through ``ray.tune.register_env``.
    """

    def __init__(self, config: EnvConfig | Mapping[str, Any] | None = None) -> None:
        super().__init__()
        self.env = AUVCaptureEnv(config=resolve_env_config(config))
        agents = list(self.env.possible_agents)
        self.possible_agents = agents  # type: ignore[assignment]  # RLlib: list[Hashable]
        self.agents = list(agents)  # type: ignore[assignment]
        self.observation_spaces = {a: self.env.observation_space(a) for a in agents}
        self.action_spaces = {a: self.env.action_space(a) for a in agents}

    @property
    def config(self) -> EnvConfig:
        """The env's config."""
        return self.env.config

    def reset(  # type: ignore[override]  # RLlib types agent ids as Hashable; ours are str
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start an episode (``seed=None`` continues the env's generator).

        Returns:
            ``(observations, infos)`` per AUV.
        """
        obs, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.agents)
        return obs, infos

    def step(  # type: ignore[override]  # RLlib types agent ids as Hashable; ours are str
        self, action_dict: dict[str, Any]
    ) -> tuple[dict[str, Any], dict[str, float], dict[str, bool], dict[str, bool], dict[str, Any]]:
        """Step the live AUVs; ``__all__`` is set when the parallel env has no agents left.

        Args:
            action_dict: One action per live AUV.

        Returns:
            ``(observations, rewards, terminateds, truncateds, infos)`` per AUV
            live at the start of the step, with ``"__all__"`` in the two flag dicts.
        """
        obs, rewards, terms, truncs, infos = self.env.step(action_dict)
        self.agents = list(self.env.agents)
        over = not self.agents
        truncated = over and any(truncs.values())  # max_steps ran out (no mission end)
        terms = {**terms, "__all__": over and not truncated}
        truncs = {**truncs, "__all__": truncated}
        return obs, rewards, terms, truncs, infos

    def render(self) -> Any:
        """The parallel env's ``render()``."""
        return self.env.render()

    def close(self) -> None:
        """Close the parallel env."""
        self.env.close()


def resolve_env_config(config: EnvConfig | Mapping[str, Any] | None) -> EnvConfig:
    """The :class:`EnvConfig` of an ``env_config`` mapping ``{"scenario": ..., "overrides": {...}}``.

    Args:
        config: A config, such a mapping, or ``None`` for the defaults.

    Raises:
        ConfigError, ScenarioError: An invalid scenario or override.
    """
    if isinstance(config, EnvConfig):
        return config
    config = dict(config or {})
    unknown = set(config) - {"scenario", "overrides"}
    if unknown:
        raise ValueError(f"env_config keys are 'scenario' and 'overrides', got {sorted(unknown)}")
    overrides = dict(config.get("overrides") or {})
    scenario = config.get("scenario")
    if scenario:
        from auv_capture_env.scenarios import load_scenario

        return load_scenario(str(scenario), **overrides)
    return config_from_dict(None, **overrides)


def make_rllib_env(env_config: Mapping[str, Any] | None = None) -> AUVCaptureRLlibEnv:
    """The env creator registered with ``ray.tune.register_env``."""
    return AUVCaptureRLlibEnv(env_config)


def register_rllib_env(name: str = ENV_NAME) -> str:
    """Register the env with ``ray.tune`` under ``name`` (on the driver; RLlib ships it to the workers).

    Returns:
        ``name``, for ``AlgorithmConfig.environment(name, env_config=...)``.
    """
    from ray.tune.registry import register_env

    register_env(name, make_rllib_env)
    return name


def shared_mapping(agent_id: str, episode: Any = None, **kwargs: Any) -> str:  # noqa: ARG001 - RLlib's signature
    """RLlib ``policy_mapping_fn``: every AUV is driven by the module :data:`SHARED`.

    Defined here, not in a script, so that env runners on other nodes can import it.
    """
    return SHARED


def per_agent_mapping(agent_id: str, episode: Any = None, **kwargs: Any) -> str:  # noqa: ARG001 - RLlib's signature
    """RLlib ``policy_mapping_fn``: each AUV is driven by the module named after it (``auv_0``, ...)."""
    return agent_id
