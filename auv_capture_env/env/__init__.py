"""Adapters from the batch-first core to the PettingZoo API (no simulation logic lives here)."""

from auv_capture_env.env.actions import InvalidActionError
from auv_capture_env.env.parallel_env import AUVCaptureEnv
from auv_capture_env.env.vector_layout import Field, VectorLayout

__all__ = ["AUVCaptureEnv", "Field", "InvalidActionError", "VectorLayout"]
