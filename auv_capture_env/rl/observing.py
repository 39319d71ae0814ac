"""Kept for imports of the old path: :class:`ObservingPolicy` now lives in :mod:`auv_capture_env.policies.observing`.

It moved so that the numpy ``pretrained:`` policies (in ``policies/``) share it
without importing the ``rl`` package.
"""

from __future__ import annotations

from auv_capture_env.policies.observing import ObservingPolicy

__all__ = ["ObservingPolicy"]
