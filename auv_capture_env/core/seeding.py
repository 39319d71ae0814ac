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
(``pcg_setseq_128_srandom_r``) on Python integers. numpy keeps both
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

import numpy as np

__all__ = ["VERIFIED", "pcg64_states", "reseed"]

_MASK32 = 0xFFFFFFFF
_MASK128 = (1 << 128) - 1
# numpy/random/bit_generator.pyx: SeedSequence's hash constants.
_INIT_A, _MULT_A = 0x43B0D7E5, 0x931E8875
_INIT_B, _MULT_B = 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R = 0xCA01F9DD, 0x4973F715
_XSHIFT = np.uint32(16)
_POOL_SIZE = 4
# numpy/random/src/pcg64: the 128-bit LCG multiplier.
_PCG64_MULT = 0x2360ED051FC65DA44385DF649FCCF645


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


def _seed_words(seeds: np.ndarray) -> np.ndarray:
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


def _pcg64_state(words: Sequence[int]) -> tuple[int, int]:
    """``(state, inc)`` of PCG64 seeded with ``words`` = (seed high, seed low, sequence high, sequence low)."""
    seed = (words[0] << 64) | words[1]
    inc = ((((words[2] << 64) | words[3]) << 1) | 1) & _MASK128
    state = (inc + seed) & _MASK128  # srandom: state = 0; step; state += seed
    return (state * _PCG64_MULT + inc) & _MASK128, inc  # ... step


def _reference_state(seed: int) -> tuple[int, int]:
    inner = np.random.default_rng(seed).bit_generator.state["state"]
    return int(inner["state"]), int(inner["inc"])


def _check() -> bool:
    seeds = np.array([0, 1, 12345, 2**31 - 1, 2**32 - 1], dtype=np.int64)
    words = _seed_words(seeds).tolist()
    return all(_pcg64_state(w) == _reference_state(s) for s, w in zip(seeds.tolist(), words, strict=True))


def pcg64_states(seeds: np.ndarray) -> list[tuple[int, int]]:
    """The PCG64 ``(state, inc)`` that ``np.random.default_rng(s)`` starts from, for each seed.

    Args:
        seeds: ``(B,)`` non-negative integers.

    Raises:
        ValueError: A seed is negative.
    """
    seeds = np.asarray(seeds, dtype=np.int64).reshape(-1)
    if seeds.size and int(seeds.min()) < 0:
        raise ValueError(f"seeds must be non-negative, got {int(seeds.min())}")
    fast = (seeds <= _MASK32) if VERIFIED else np.zeros(seeds.shape, dtype=bool)
    out: list[tuple[int, int]] = [(0, 0)] * seeds.size
    for i, w in zip(np.flatnonzero(fast).tolist(), _seed_words(seeds[fast]).tolist(), strict=True):
        out[i] = _pcg64_state(w)
    for i in np.flatnonzero(~fast).tolist():
        out[i] = _reference_state(int(seeds[i]))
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
    for g, (state, inc) in zip(generators, pcg64_states(seeds), strict=True):
        bit_generator = g.bit_generator
        if not isinstance(bit_generator, np.random.PCG64):
            raise TypeError(f"reseed needs PCG64 generators, got {type(bit_generator).__name__}")
        bit_generator.state = {
            "bit_generator": "PCG64",
            "state": {"state": state, "inc": inc},
            "has_uint32": 0,
            "uinteger": 0,
        }


#: Whether this module's SeedSequence and PCG64 seeding match the installed numpy (checked at import).
VERIFIED: bool = _check()
