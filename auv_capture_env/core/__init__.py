"""The simulation core: pure numpy, batch-first, no API, screen or policy imports.

:class:`~auv_capture_env.core.step.Simulator` resets and steps B worlds of one
:class:`~auv_capture_env.core.params.EnvConfig`; the state is a
:class:`~auv_capture_env.core.state.WorldState` of ``(B, ...)`` arrays.
"""

from auv_capture_env.core.config import config_from_dict, config_to_dict
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.state import WorldState
from auv_capture_env.core.step import Simulator, StepEvents
from auv_capture_env.core.views import TeamView

__all__ = [
    "ConfigError",
    "EnvConfig",
    "Simulator",
    "StepEvents",
    "TeamView",
    "WorldState",
    "config_from_dict",
    "config_to_dict",
]
