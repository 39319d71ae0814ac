"""Keep scrapped-AUV ("ghost") slots out of PPO's losses.

:class:`~auv_capture_env.rl.vec_env.AUVCaptureSB3VecEnv` marks every
transition of a slot whose AUV is already scrapped with
``infos[k]["ghost"] = True`` (its action was ignored, its reward is 0). SB3's
``RolloutBuffer`` has a fixed ``n_steps x n_envs`` shape, so these samples
are stored like any other; :class:`MaskedRolloutBuffer` remembers which ones
are ghosts and leaves them out of the minibatches, so they count in neither
the policy, value nor entropy loss (advantages are still computed over the
whole buffer, where the ghosts' own episodes end with a true terminal and
never leak into real ones). :class:`GhostMaskCallback` fills the mask from
the infos. Use both::

    model = PPO("MlpPolicy", venv, rollout_buffer_class=MaskedRolloutBuffer,
                rollout_buffer_kwargs={"seed": 0})
    model.learn(100_000, callback=GhostMaskCallback())

Without the callback every sample counts, as with SB3's own buffer.
"""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import numpy as np
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import RolloutBufferSamples

__all__ = ["GhostMaskCallback", "MaskedRolloutBuffer"]


class MaskedRolloutBuffer(RolloutBuffer):
    """A ``RolloutBuffer`` whose minibatches contain only the samples marked active.

    Args:
        *args: As for ``RolloutBuffer``.
        seed: Seed of the buffer's own generator for shuffling (SB3's buffer
            uses numpy's global one; this one does not).
        **kwargs: As for ``RolloutBuffer``.
    """

    def __init__(self, *args: Any, seed: int | None = None, **kwargs: Any) -> None:
        self._rng = np.random.default_rng(seed)
        super().__init__(*args, **kwargs)

    def reset(self) -> None:
        """Empty the buffer; every sample is active until marked otherwise."""
        self.active = np.ones((self.buffer_size, self.n_envs), dtype=bool)
        super().reset()

    def mark(self, active: np.ndarray) -> None:
        """Mark the samples of the next :meth:`add` (one per env) as active (``True``) or ghost."""
        self.active[self.pos] = np.asarray(active, dtype=bool)

    @property
    def num_active(self) -> int:
        """Active samples in the buffer."""
        return int(np.count_nonzero(self.active))

    def get(self, batch_size: int | None = None) -> Generator[RolloutBufferSamples, None, None]:
        """Shuffled minibatches of ``batch_size`` active samples (the last one may be smaller)."""
        assert self.full, "the buffer is not full"
        if not self.generator_ready:
            for name in ("observations", "actions", "values", "log_probs", "advantages", "returns"):
                self.__dict__[name] = self.swap_and_flatten(self.__dict__[name])
            self._flat_active = self.active.swapaxes(0, 1).reshape(-1)
            self.generator_ready = True
        candidates = np.flatnonzero(self._flat_active)
        if candidates.size == 0:  # a rollout of ghosts only: fall back to every sample rather than none
            candidates = np.arange(self._flat_active.size)
        indices = self._rng.permutation(candidates)
        if batch_size is None:
            batch_size = indices.size
        for start in range(0, indices.size, batch_size):
            yield self._get_samples(indices[start : start + batch_size])


class GhostMaskCallback(BaseCallback):
    """Marks each step's ghost slots (``infos[k]["ghost"]``) in a :class:`MaskedRolloutBuffer`.

    SB3 calls ``on_step`` after ``env.step`` and before storing the step in
    the rollout buffer, so the mask is written at the position the step is
    about to fill. It does nothing for other buffers and algorithms.
    """

    def _on_step(self) -> bool:
        buffer = getattr(self.model, "rollout_buffer", None)
        infos = self.locals.get("infos")
        if isinstance(buffer, MaskedRolloutBuffer) and infos is not None:
            buffer.mark(np.array([not info.get("ghost", False) for info in infos]))
        return True
