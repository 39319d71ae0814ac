"""Reseed many generators at once, each exactly as ``np.random.default_rng(seed)`` would start.

The vector env starts a new episode in every world that ended, and each
episode has its own seed (``seed + b + k * B``). Building a new
``np.random.default_rng(seed)`` for each costs about 12 us, most of it
numpy's :class:`~numpy.random.SeedSequence` hashing the seed word by word in
Python-level loops; at B = 1024 with short episodes that is a tenth of the
step.

:func:`reseed` keeps the worlds' :class:`~numpy.random.Generator` objects
and sets their :class:`~numpy.random.PCG64` states to the ones
``default_rng(seed)`` starts from. The SeedSequence hash (numpy's
``mix_entropy`` and ``generate_state`` on a pool of four 32-bit words) runs
as array operations over all seeds together, and the PCG64 seeding
(``pcg_setseq_128_srandom_r``) in one compiled loop
(:func:`~auv_capture_env.core.pcg64.seeded_words`), giving each state as
four uint64 words (:data:`~auv_capture_env.core.pcg64.WORDS`). numpy keeps both
algorithms fixed across releases (NEP 19: a seeded ``default_rng`` gives the
same stream in every version); :data:`VERIFIED` checks this module against
the installed numpy once at import, and when they differ :func:`reseed` falls
back to building each state with ``default_rng`` (same result, slower).
``tests/test_seeding.py`` compares the two over many seeds.

Seeds must be non-negative integers, as for ``default_rng``; seeds of 2**32
or more (more than one entropy word) take the ``default_rng`` path.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from auv_capture_env.core.jit import kernel
from auv_capture_env.core.pcg64 import seeded_words, state_dict, words_of

__all__ = ["VERIFIED", "pcg64_words", "reseed"]

_MASK32 = 0xFFFFFFFF
# numpy/random/bit_generator.pyx: SeedSequence's hash constants.
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R = 0xCA01F9DD, 0x4973F715
_XSHIFT = np.uint32(16)
_POOL_SIZE = 4


def _hash_constants(init: int, mult: int, count: int) -> list[np.uint32]:
    """The hash constant after each of ``count`` uses: it is multiplied before each is used (as numpy does)."""
    out, h = [], init
    for _ in range(count):
        out.append(np.uint32(h))
        h = (h * mult) & _MASK32
    return out


# mix_entropy uses the constant POOL + POOL * (POOL - 1) times; generate_state(4, uint64) 8 times.
_MIX_CONSTANTS = _hash_constants(_INIT_A, _MULT_A, _POOL_SIZE * _POOL_SIZE)
_STATE_CONSTANTS = _hash_constants(_INIT_B, _MULT_B, 2 * _POOL_SIZE)
_MULT_A32 = [np.uint32((int(h) * _MULT_A) & _MASK32) for h in _MIX_CONSTANTS]
_MULT_B32 = [np.uint32((int(h) * _MULT_B) & _MASK32) for h in _STATE_CONSTANTS]


def seed_sequence_words_numpy(seeds: np.ndarray) -> np.ndarray:
    """``SeedSequence(s).generate_state(4, np.uint64)`` for one-word seeds ``s < 2**32``, as ``(B, 4)`` uint64."""
    entropy = seeds.astype(np.uint32)
    zeros = np.zeros_like(entropy)
    calls = iter(range(len(_MIX_CONSTANTS)))

    def hashmix(value: np.ndarray) -> np.ndarray:
        i = next(calls)
        value = (value ^ _MIX_CONSTANTS[i]) * _MULT_A32[i]
        return value ^ (value >> _XSHIFT)

    mixer = [hashmix(entropy)] + [hashmix(zeros) for _ in range(_POOL_SIZE - 1)]
    for src in range(_POOL_SIZE):
        for dst in range(_POOL_SIZE):
            if src != dst:
                mixed = np.uint32(_MIX_MULT_L) * mixer[dst] - np.uint32(_MIX_MULT_R) * hashmix(mixer[src])
                mixer[dst] = mixed ^ (mixed >> _XSHIFT)
    words = []
    for i in range(2 * _POOL_SIZE):
        value = (mixer[i % _POOL_SIZE] ^ _STATE_CONSTANTS[i]) * _MULT_B32[i]
        words.append(value ^ (value >> _XSHIFT))
    return np.ascontiguousarray(np.stack(words, axis=1)).view(np.uint64)


_MIX_A = np.array(_MIX_CONSTANTS, dtype=np.uint64)
_MUL_A = np.array(_MULT_A32, dtype=np.uint64)
_STATE_B = np.array(_STATE_CONSTANTS, dtype=np.uint64)
_MUL_B = np.array(_MULT_B32, dtype=np.uint64)
_LOW32 = np.uint64(_MASK32)
_SHIFT16, _SHIFT32 = np.uint64(16), np.uint64(32)
_MIX_L, _MIX_R = np.uint64(_MIX_MULT_L), np.uint64(_MIX_MULT_R)


def _seed_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random one-word seeds, 0 and 2**32 - 1 among them."""
    seeds = rng.integers(0, 2**32, int(rng.integers(0, 12)), dtype=np.int64)
    if seeds.size:
        seeds[0] = (0, 2**32 - 1)[int(rng.integers(0, 2))]
    return (seeds,)


@kernel(reference=seed_sequence_words_numpy, example=_seed_example)
def seed_sequence_words(seeds: np.ndarray) -> np.ndarray:
    """:func:`seed_sequence_words_numpy` in one compiled loop: 32-bit arithmetic in uint64, masked (bit-identical)."""
    out = np.empty((seeds.shape[0], 4), dtype=np.uint64)
    mixer = np.empty(_POOL_SIZE, dtype=np.uint64)
    for k in range(seeds.shape[0]):
        calls = 0
        for i in range(_POOL_SIZE):  # hashmix of the entropy word, then of the zero padding
            value = (np.uint64(seeds[k]) & _LOW32) if i == 0 else np.uint64(0)
            value = ((value ^ _MIX_A[calls]) * _MUL_A[calls]) & _LOW32
            mixer[i] = value ^ (value >> _SHIFT16)
            calls += 1
        for src in range(_POOL_SIZE):
            for dst in range(_POOL_SIZE):
                if src != dst:
                    value = ((mixer[src] ^ _MIX_A[calls]) * _MUL_A[calls]) & _LOW32
                    hashed = value ^ (value >> _SHIFT16)
                    calls += 1
                    mixed = (_MIX_L * mixer[dst] - _MIX_R * hashed) & _LOW32
                    mixer[dst] = mixed ^ (mixed >> _SHIFT16)
        for j in range(_POOL_SIZE):  # generate_state: two 32-bit words per uint64, low word first
            low = ((mixer[(2 * j) % _POOL_SIZE] ^ _STATE_B[2 * j]) * _MUL_B[2 * j]) & _LOW32
            high = ((mixer[(2 * j + 1) % _POOL_SIZE] ^ _STATE_B[2 * j + 1]) * _MUL_B[2 * j + 1]) & _LOW32
            out[k, j] = (low ^ (low >> _SHIFT16)) | ((high ^ (high >> _SHIFT16)) << _SHIFT32)
    return out


def _reference_words(seed: int) -> tuple[int, int, int, int]:
    inner = np.random.default_rng(seed).bit_generator.state["state"]
    return words_of(int(inner["state"]), int(inner["inc"]))


def _check() -> bool:
    # The numpy references (the kernels equal them bit for bit): checking at import must not import numba.
    seeds = np.array([0, 1, 12345, 2**31 - 1, 2**32 - 1], dtype=np.int64)
    words = seeded_words.reference(seed_sequence_words.reference(seeds)).tolist()
    return all(tuple(w) == _reference_words(s) for s, w in zip(seeds.tolist(), words, strict=True))


def pcg64_words(seeds: np.ndarray) -> np.ndarray:
    """The PCG64 state that ``np.random.default_rng(s)`` starts from, for each seed, as ``(B, 4)`` uint64 words.

    Args:
        seeds: ``(B,)`` non-negative integers.

    Returns:
        One row of :data:`~auv_capture_env.core.pcg64.WORDS` per seed.

    Raises:
        ValueError: A seed is negative.
    """
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    if seeds.size and int(seeds.min()) < 0:
        raise ValueError(f"seeds must be non-negative, got {int(seeds.min())}")
    fast = (seeds <= _MASK32) if VERIFIED else np.zeros(seeds.shape, dtype=bool)
    out = np.empty((seeds.size, 4), dtype=np.uint64)
    out[fast] = seeded_words(seed_sequence_words(seeds[fast]))
    for i in np.flatnonzero(~fast).tolist():
        out[i] = _reference_words(int(seeds[i]))
    return out


def reseed(generators: Sequence[np.random.Generator], seeds: np.ndarray) -> None:
    """Restart each PCG64-backed generator as ``np.random.default_rng(seed)`` would start, in place.

    Args:
        generators: Generators built with ``np.random.default_rng`` (PCG64).
        seeds: One non-negative integer per generator.

    Raises:
        ValueError: Lengths differ, or a seed is negative.
        TypeError: A generator's bit generator is not PCG64.
    """
    if len(generators) != len(seeds):
        raise ValueError(f"{len(generators)} generators but {len(seeds)} seeds")
    for g in generators:
        if not isinstance(g.bit_generator, np.random.PCG64):
            raise TypeError(f"reseed needs PCG64 generators, got {type(g.bit_generator).__name__}")
    for g, words in zip(generators, pcg64_words(seeds), strict=True):
        g.bit_generator.state = state_dict(words)


#: Whether this module's SeedSequence and PCG64 seeding match the installed numpy (checked at import).
VERIFIED: bool = _check()
