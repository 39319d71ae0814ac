"""Vectorized ``auv_capture_v1``: B worlds stepped in one call on the batch-first core (numpy only).

* :class:`AUVCaptureVectorEnv`: arrays ``(B, N, ...)`` in and out, same-step
  autoreset, each world equal to a lone ``parallel_env``.
* :class:`AUVCaptureGymVectorEnv`: the same behind Gymnasium's ``VectorEnv``
  (``AUVCaptureVectorEnv.as_gymnasium_vector()``).
"""

from auv_capture_env.vector.gym import AUVCaptureGymVectorEnv
from auv_capture_env.vector.vector_env import AUVCaptureVectorEnv

__all__ = ["AUVCaptureGymVectorEnv", "AUVCaptureVectorEnv"]
