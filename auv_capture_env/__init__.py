"""auv_capture_env: a benchmark for multi-AUV cooperative target capture.

>>> from auv_capture_env import auv_capture_v1
>>> env = auv_capture_v1.parallel_env()

Importing this package never imports torch.
"""

from importlib import metadata as _metadata

from auv_capture_env import auv_capture_v1
from auv_capture_env.core.config import config_from_dict
from auv_capture_env.core.obstacles import LayoutError
from auv_capture_env.core.params import ConfigError, EnvConfig
from auv_capture_env.core.views import TeamView
from auv_capture_env.env import AUVCaptureEnv, InvalidActionError, VectorLayout
from auv_capture_env.policies import Policy, make_policy, policy_names
from auv_capture_env.rl import register_envs as _register_envs  # noqa: F401 - Gymnasium ids, sb3: prefix; no torch
from auv_capture_env.rollout import run_episode
from auv_capture_env.scenarios import list_scenarios, load_scenario
from auv_capture_env.vector import AUVCaptureVectorEnv

try:
    __version__ = _metadata.version("auv-capture-env")
except _metadata.PackageNotFoundError:  # a source tree used without installing it
    __version__ = "0+unknown"

__all__ = [
    "AUVCaptureEnv",
    "AUVCaptureVectorEnv",
    "ConfigError",
    "EnvConfig",
    "InvalidActionError",
    "LayoutError",
    "Policy",
    "TeamView",
    "VectorLayout",
    "__version__",
    "auv_capture_v1",
    "config_from_dict",
    "list_scenarios",
    "load_scenario",
    "make_policy",
    "policy_names",
    "run_episode",
]
