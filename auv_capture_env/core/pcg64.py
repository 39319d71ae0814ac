"""numpy's PCG64 streams of many worlds as one array: uniform draws in one compiled loop.

A world's :class:`~numpy.random.PCG64` state is two 128-bit numbers, the
LCG state and its increment. :data:`WORDS` holds them as four uint64 words
per world, ``(state_hi, state_lo, inc_hi, inc_lo)``, and :func:`draw_uniform`
advances any rows of such an array as numpy does
(``numpy/random/src/pcg64``: the 128-bit LCG step, then the XSL-RR output)
and turns each output into a double as ``Generator.random`` does (the top
53 bits times 2**-53). So a row drawn here gives the same numbers, and ends
in the same state, as a ``Generator(PCG64)`` in that state would.

The vector env's restarts use it: a restarting world draws a few dozen
uniform numbers for its layout in up to five calls, and five calls to each
of some eighty generators per step cost more than the draws. With the
states in one array, each call is one compiled loop over all the worlds
(:class:`~auv_capture_env.core.random.BatchedGenerator` keeps the array and
writes each state back into its generator before anything else draws from
it). ``tests/test_pcg64.py`` compares the draws and the states with numpy's.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_capture_env.core import _ziggurat
from auv_capture_env.core.jit import kernel

__all__ = ["WORDS", "draw_normal", "draw_uniform", "seeded_words", "state_dict", "words_of"]

#: The four uint64 words of a state, in column order.
WORDS = ("state_hi", "state_lo", "inc_hi", "inc_lo")

_MASK64 = (1 << 64) - 1
_MASK128 = (1 << 128) - 1
# numpy/random/src/pcg64/pcg64.h: PCG_DEFAULT_MULTIPLIER_128, whole and as two words.
_MULT = 0x2360ED051FC65DA44385DF649FCCF645
_MULT_HI = np.uint64(_MULT >> 64)
_MULT_LO = np.uint64(_MULT & _MASK64)
_LOW32 = np.uint64(0xFFFFFFFF)
_S11, _S32, _S58, _S63 = np.uint64(11), np.uint64(32), np.uint64(58), np.uint64(63)
_TO_DOUBLE = 1.0 / 9007199254740992.0  # 2**-53, numpy's next_double
_S1, _S8 = np.uint64(1), np.uint64(8)
_BYTE, _MANTISSA = np.uint64(0xFF), np.uint64(0x000FFFFFFFFFFFFF)
_KI = np.array(_ziggurat.KI, dtype=np.uint64)
_WI = np.array(_ziggurat.WI)
_FI = np.array(_ziggurat.FI)
_NOR_R, _NOR_INV_R = _ziggurat.NOR_R, _ziggurat.NOR_INV_R


def words_of(state: int, inc: int) -> tuple[int, int, int, int]:
    """The four words of a PCG64 ``(state, inc)`` given as Python integers."""
    return state >> 64, state & _MASK64, inc >> 64, inc & _MASK64


def state_dict(words: Any) -> dict[str, Any]:
    """``PCG64.state`` for a row of words (no buffered 32-bit half: every row here draws only doubles)."""
    s_hi, s_lo, i_hi, i_lo = (int(w) for w in words)
    return {
        "bit_generator": "PCG64",
        "state": {"state": (s_hi << 64) | s_lo, "inc": (i_hi << 64) | i_lo},
        "has_uint32": 0,
        "uinteger": 0,
    }


def _step(s_hi: np.uint64, s_lo: np.uint64, i_hi: np.uint64, i_lo: np.uint64) -> tuple[np.uint64, np.uint64]:
    """One LCG step, ``state * MULT + inc`` modulo 2**128, on uint64 words (the low words' product from 32-bit halves)."""
    a0, a1 = s_lo & _LOW32, s_lo >> _S32
    b0, b1 = _MULT_LO & _LOW32, _MULT_LO >> _S32
    p00, p01, p10, p11 = a0 * b0, a0 * b1, a1 * b0, a1 * b1
    mid = (p00 >> _S32) + (p01 & _LOW32) + (p10 & _LOW32)
    carry_hi = p11 + (p01 >> _S32) + (p10 >> _S32) + (mid >> _S32)
    lo = (mid << _S32) | (p00 & _LOW32)
    hi = s_hi * _MULT_LO + s_lo * _MULT_HI + carry_hi
    new_lo = lo + i_lo
    return hi + i_hi + (np.uint64(1) if new_lo < lo else np.uint64(0)), new_lo


def _next(s_hi: np.uint64, s_lo: np.uint64, i_hi: np.uint64, i_lo: np.uint64) -> tuple[np.uint64, np.uint64, np.uint64]:
    """The state after one step and its XSL-RR output (numpy's ``pcg64_next64``)."""
    s_hi, s_lo = _step(s_hi, s_lo, i_hi, i_lo)
    x = s_hi ^ s_lo
    rot = s_hi >> _S58  # rotate hi ^ lo right by the top six bits of hi
    return s_hi, s_lo, (x >> rot) | (x << ((np.uint64(64) - rot) & _S63))


def _double(value: np.uint64) -> float:
    """What numpy's ``next_double`` makes of a 64-bit output: its top 53 bits times 2**-53."""
    return float(value >> _S11) * _TO_DOUBLE


def seeded_words_numpy(seed_words: np.ndarray) -> np.ndarray:
    """The state words PCG64 starts from when seeded with ``seed_words`` (numpy's ``pcg64_set_seed``), on Python integers.

    Args:
        seed_words: ``(B, 4)`` uint64: seed high, seed low, sequence high,
            sequence low (what ``SeedSequence.generate_state(4, np.uint64)``
            gives).

    Returns:
        ``(B, 4)`` uint64 states (:data:`WORDS`).
    """
    out = np.empty(seed_words.shape, dtype=np.uint64)
    for k, (w0, w1, w2, w3) in enumerate(seed_words.tolist()):
        seed = (w0 << 64) | w1
        inc = ((((w2 << 64) | w3) << 1) | 1) & _MASK128
        state = (inc + seed) & _MASK128  # pcg_setseq_128_srandom_r: state = 0; step; state += seed
        out[k] = words_of((state * _MULT + inc) & _MASK128, inc)  # ... step
    return out


def _seed_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random seed words, some all ones (the carries)."""
    words = rng.integers(0, 2**64, (int(rng.integers(0, 9)), 4), dtype=np.uint64, endpoint=False)
    if len(words) and rng.random() < 0.3:
        words[0] = np.uint64(2**64 - 1)
    return (words,)


@kernel(reference=seeded_words_numpy, example=_seed_example, helpers=(_step,))
def seeded_words(seed_words: np.ndarray) -> np.ndarray:
    """:func:`seeded_words_numpy`, which documents it, in one compiled loop (bit-identical)."""
    out = np.empty(seed_words.shape, dtype=np.uint64)
    one = np.uint64(1)
    for k in range(seed_words.shape[0]):
        w0, w1, w2, w3 = seed_words[k, 0], seed_words[k, 1], seed_words[k, 2], seed_words[k, 3]
        i_hi, i_lo = (w2 << one) | (w3 >> _S63), (w3 << one) | one
        lo = i_lo + w1
        hi = i_hi + w0 + (one if lo < i_lo else np.uint64(0))
        out[k, 0], out[k, 1] = _step(hi, lo, i_hi, i_lo)
        out[k, 2], out[k, 3] = i_hi, i_lo
    return out


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def draw_uniform_numpy(words: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    """Fills ``out[k]`` with uniform numbers in ``[0, 1)`` from the state ``words[rows[k]]``, advancing it in place.

    Args:
        words: ``(W, 4)`` uint64 states (:data:`WORDS`).
        rows: ``(R,)`` rows of ``words`` to draw from, each at most once.
        out: ``(R, K)`` float64, filled row by row in C order.
    """
    _draw_with_numpy(words, rows, out, "random")


def _draw_with_numpy(words: np.ndarray, rows: np.ndarray, out: np.ndarray, method: str) -> None:
    """Fills ``out[k]`` by ``Generator.<method>(out=...)`` from the state ``words[rows[k]]``, advancing it."""
    bit_generator: np.random.BitGenerator = np.random.PCG64()
    generator = np.random.Generator(bit_generator)
    draw = getattr(generator, method)
    for k, row in enumerate(rows.tolist()):
        bit_generator.state = state_dict(words[row])
        draw(out=out[k])
        inner = bit_generator.state["state"]
        words[row] = words_of(int(inner["state"]), int(inner["inc"]))


def _uniform_example(rng: np.random.Generator) -> tuple[Any, ...]:
    """Random states (a few with all-ones or zero words), some rows drawn from, of 0-40 numbers each."""
    w = int(rng.integers(1, 9))
    words = rng.integers(0, 2**64, (w, 4), dtype=np.uint64, endpoint=False)
    words[:, 3] |= np.uint64(1)  # an increment is odd
    if rng.random() < 0.3:
        words[0, :2] = np.uint64(2**64 - 1) if rng.random() < 0.5 else np.uint64(0)
    rows = rng.permutation(w)[: int(rng.integers(0, w + 1))]
    return words, rows, np.empty((rows.size, int(rng.integers(0, 41))))


# Kernel/reference pair with draw_uniform_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks draw_uniform against it bit for bit.
@kernel(reference=draw_uniform_numpy, example=_uniform_example, helpers=(_step, _next, _double))
def draw_uniform(words: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    """:func:`draw_uniform_numpy`, which documents it, in one compiled loop (bit-identical)."""
    count = out.shape[1]
    for k in range(rows.shape[0]):
        row = rows[k]
        s_hi, s_lo, i_hi, i_lo = words[row, 0], words[row, 1], words[row, 2], words[row, 3]
        for j in range(count):
            s_hi, s_lo, value = _next(s_hi, s_lo, i_hi, i_lo)
            out[k, j] = _double(value)
        words[row, 0], words[row, 1] = s_hi, s_lo


# The numpy reference of a compiled kernel (below): kept alike by design, checked by tests/test_jit.py.
def draw_normal_numpy(words: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    """Fills ``out[k]`` with standard normal numbers from the state ``words[rows[k]]``, advancing it in place.

    ``Generator.standard_normal`` row by row; the arguments are those of
    :func:`draw_uniform_numpy`.
    """
    _draw_with_numpy(words, rows, out, "standard_normal")


# Kernel/reference pair with draw_normal_numpy: alike by design (AGENTS.md, "Kernels mirror numpy");
# tests/test_jit.py checks draw_normal against it bit for bit.
@kernel(reference=draw_normal_numpy, example=_uniform_example, helpers=(_step, _next, _double))
def draw_normal(words: np.ndarray, rows: np.ndarray, out: np.ndarray) -> None:
    """:func:`draw_normal_numpy` in one compiled loop: numpy's ziggurat (``random_standard_normal``), bit-identical."""
    count = out.shape[1]
    for k in range(rows.shape[0]):
        row = rows[k]
        s_hi, s_lo, i_hi, i_lo = words[row, 0], words[row, 1], words[row, 2], words[row, 3]
        for j in range(count):
            while True:
                s_hi, s_lo, r = _next(s_hi, s_lo, i_hi, i_lo)
                idx = r & _BYTE
                r = r >> _S8
                rabs = (r >> _S1) & _MANTISSA
                x = float(rabs) * _WI[idx]
                if r & _S1:
                    x = -x
                if rabs < _KI[idx]:  # the rectangle: most draws end here
                    break
                if idx == 0:  # the tail beyond NOR_R
                    while True:
                        s_hi, s_lo, u = _next(s_hi, s_lo, i_hi, i_lo)
                        xx = -_NOR_INV_R * math.log1p(-_double(u))
                        s_hi, s_lo, u = _next(s_hi, s_lo, i_hi, i_lo)
                        yy = -math.log1p(-_double(u))
                        if yy + yy > xx * xx:
                            x = -(_NOR_R + xx) if (rabs >> _S8) & _S1 else _NOR_R + xx
                            break
                    break
                s_hi, s_lo, u = _next(s_hi, s_lo, i_hi, i_lo)
                if (_FI[idx - 1] - _FI[idx]) * _double(u) + _FI[idx] < math.exp(-0.5 * x * x):
                    break
            out[k, j] = x
        words[row, 0], words[row, 1] = s_hi, s_lo
