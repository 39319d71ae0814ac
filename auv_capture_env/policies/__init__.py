"""Policies behind one protocol, registered by name (see :func:`make_policy`)."""

from auv_capture_env.policies import apf as _apf  # noqa: F401
from auv_capture_env.policies import astar as _astar  # noqa: F401
from auv_capture_env.policies import bnwn as _bnwn  # noqa: F401 - registers bnwn and bnwn-novvs
from auv_capture_env.policies import pretrained as _pretrained  # noqa: F401 - registers pretrained:NAME and npz:
from auv_capture_env.policies import simple as _simple  # noqa: F401 - registers greedy and random
from auv_capture_env.policies import som as _som  # noqa: F401
from auv_capture_env.policies.base import Policy, make_policy, policy_names, register_policy
from auv_capture_env.policies.controller import velocity_to_action

__all__ = ["Policy", "make_policy", "policy_names", "register_policy", "velocity_to_action"]
