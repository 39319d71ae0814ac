"""Randomness of B worlds, each from its own stream: :class:`BatchedGenerator`.

The core draws every random number batch-first: a call with
``size=(B, ...)`` gives world ``b`` row ``b``. With a plain
``np.random.Generator`` all worlds share one stream (the B = 1 env, or a
batch that only needs to be random). With a :class:`BatchedGenerator`, row
``b`` comes from world ``b``'s own generator, drawn exactly as a B = 1 call of
the same shape would draw it, so world ``b`` of a batch evolves exactly like a
lone env seeded the same way, whatever the other worlds do.

Three stream facts make that hold (``tests/test_vector.py`` checks them):

* a draw of shape ``(1, *rest)`` takes the same numbers from the stream as one
  of shape ``rest``;
* numbers of one kind drawn in two calls equal those of one call of the summed
  size (numpy fills arrays element by element, in C order);
* ``Generator.normal(loc, scale, size)`` is ``loc + scale *
  standard_normal(size)``, element by element.

How the worlds' streams are drawn without a Python loop over the worlds:

* **State array** (with the compiled kernels, the default): every world's
  PCG64 state is a row of one ``(B, 4)`` uint64 array, and each call draws
  for all the worlds in one compiled loop with numpy's own arithmetic
  (:mod:`auv_capture_env.core.pcg64`: uniform numbers as ``Generator.random``,
  normal numbers by numpy's ziggurat). :meth:`BatchedGenerator.reseed_rows`
  writes new episodes' states into the array. The generator objects are
  brought up to date only when :attr:`BatchedGenerator.generators` is read.
* **Generators and a buffer** (without the kernels, or for generators that
  are not plain PCG64 ones): the step draws only normal numbers, a fixed
  count per world and step, so ``buffer_size`` standard normals per world are
  drawn at a time into a ``(B, buffer_size)`` block and the step's calls are
  served as slices of it; a uniform draw while normals are buffered would
  come out of stream order and raises instead.

Rejection sampling at reset redraws only the worlds still missing a valid
layout; the core narrows the generator to those rows with :func:`rows_of`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_capture_env.core import jit
from auv_capture_env.core.pcg64 import draw_normal, draw_uniform, state_dict, words_of
from auv_capture_env.core.seeding import pcg64_words, reseed

__all__ = ["BatchedGenerator", "RandomSource", "rows_of"]

_DEFAULT_BUFFER = 1024


def _shape(size: int | Sequence[int]) -> tuple[int, ...]:
    return (int(size),) if isinstance(size, (int, np.integer)) else tuple(int(s) for s in size)


def _plain_pcg64(generators: Sequence[np.random.Generator]) -> bool:
    """Whether every generator is a PCG64 one with no buffered 32-bit half (so its state is four words)."""
    for g in generators:
        bit_generator = g.bit_generator
        if not isinstance(bit_generator, np.random.PCG64) or bit_generator.state["has_uint32"]:
            return False
    return True


def _read_words(generators: Sequence[np.random.Generator]) -> np.ndarray:
    words = np.empty((len(generators), 4), dtype=np.uint64)
    for b, g in enumerate(generators):
        inner = g.bit_generator.state["state"]
        words[b] = words_of(int(inner["state"]), int(inner["inc"]))
    return words


class BatchedGenerator:
    """One random stream per world, drawn batch-first, each the stream of that world's ``np.random.Generator``.

    Implements the methods the core calls on its generator (``random``,
    ``uniform``, ``normal``, ``standard_normal``) for sizes whose first axis
    is the number of worlds of this generator. See the module docstring for
    the two ways the streams are drawn; the numbers are the same.

    Args:
        generators: World ``b``'s generator at index ``b``. With the compiled
            kernels and plain PCG64 generators (``np.random.default_rng``),
            their states are read into the state array here, and the batch
            draws from that array: drawing from these objects afterwards does
            not advance the batch.
        buffer_size: Standard normals drawn ahead per world when the streams
            are drawn from the generators (``0``: every call directly, one
            call per world); unused with the state array.
    """

    def __init__(self, generators: Sequence[np.random.Generator], buffer_size: int = _DEFAULT_BUFFER) -> None:
        gens = list(generators)
        if buffer_size < 0:
            raise ValueError(f"buffer_size must be >= 0, got {buffer_size}")
        array = jit.ENABLED and _plain_pcg64(gens)
        words = _read_words(gens) if array else np.zeros((0, 4), dtype=np.uint64)
        self._setup(gens, int(buffer_size), array, words, np.arange(len(gens), dtype=np.int64))

    def _setup(
        self, gens: list[np.random.Generator], buffer_size: int, array: bool, words: np.ndarray, rows: np.ndarray
    ) -> None:
        """Every field, for :meth:`__init__` and for the narrowed generators of :meth:`take`."""
        self._gens = gens
        self._buffer_size = buffer_size
        # State array: world b's PCG64 state is row self._rows[b] of self._words (take() shares
        # the array with the narrowed generator, whose rows are a subset).
        self._array = array
        self._words = words
        self._rows = rows
        # Buffered normals (generators only): columns [cursor, filled) of every row are drawn
        # but not yet used; each generator's state is just past its row's column filled - 1.
        self._buf = np.empty((len(self._gens), 0))
        self._cursor = 0
        self._filled = 0
        # Worlds given new generators whose buffer rows are not yet redrawn.
        self._stale: set[int] = set()

    @property
    def generators(self) -> list[np.random.Generator]:
        """The worlds' generators (a copy of the list), each set to its world's current state."""
        if self._array:
            for g, row in zip(self._gens, self._rows.tolist(), strict=True):
                g.bit_generator.state = state_dict(self._words[row])
        return list(self._gens)

    @property
    def uses_state_array(self) -> bool:
        """Whether the streams are drawn from the state array (else from the generators, with a buffer)."""
        return self._array

    @property
    def num_worlds(self) -> int:
        """Number of worlds B."""
        return len(self._gens)

    @property
    def buffer_bytes(self) -> int:
        """Bytes held by the normal-number buffer."""
        return int(self._buf.nbytes)

    def __len__(self) -> int:
        return len(self._gens)

    # ------------------------------------------------------------ views
    def take(self, rows: np.ndarray | Sequence[int]) -> BatchedGenerator:
        """An unbuffered generator of the worlds ``rows`` (sharing their streams).

        Raises:
            RuntimeError: Those worlds have buffered normals not yet used:
                drawing from their generators now would skip them.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        self._check_unbuffered(rows, "take()")
        taken = BatchedGenerator.__new__(BatchedGenerator)
        taken._setup([self._gens[i] for i in rows.tolist()], 0, self._array, self._words, self._rows[rows])
        return taken

    def set_generators(self, rows: np.ndarray | Sequence[int], generators: Sequence[np.random.Generator]) -> None:
        """Give the worlds ``rows`` new generators (a new episode's seeds); their buffered normals are dropped.

        Call :meth:`refill_rows` once the draws of their reset are done, so the
        buffer continues each new stream where the reset left it.

        Raises:
            ValueError: Lengths differ.
            TypeError: The streams are drawn from the state array and a new
                generator is not a plain PCG64 one.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        if len(rows) != len(generators):
            raise ValueError(f"{len(rows)} rows but {len(generators)} generators")
        if self._array:
            if not _plain_pcg64(generators):
                raise TypeError("this batch draws from PCG64 states: new generators must be default_rng ones")
            self._words[self._rows[rows]] = _read_words(generators)
        for i, g in zip(rows.tolist(), generators, strict=True):
            self._gens[i] = g
        self._stale |= set(rows.tolist())

    def reseed_rows(self, rows: np.ndarray | Sequence[int], seeds: np.ndarray) -> None:
        """Restart the streams of worlds ``rows`` as ``np.random.default_rng(seeds)`` would start (a new episode).

        The same as :meth:`set_generators` with new ``default_rng`` generators,
        without building them (:func:`~auv_capture_env.core.seeding.pcg64_words`);
        :meth:`refill_rows` must follow as there.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        if len(rows) != len(seeds):
            raise ValueError(f"{len(rows)} rows but {len(seeds)} seeds")
        if self._array:  # every generator was checked to be a PCG64 one when it joined the batch
            self._words[self._rows[rows]] = pcg64_words(seeds)
        else:
            reseed([self._gens[i] for i in rows.tolist()], seeds)
        self._stale |= set(rows.tolist())

    def refill_rows(self, rows: np.ndarray | Sequence[int]) -> None:
        """Redraw the unused buffered normals of ``rows`` from their streams' current state."""
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        if self._filled > self._cursor:
            for i in rows.tolist():
                self._gens[i].standard_normal(out=self._buf[i, self._cursor : self._filled])
        self._stale -= set(rows.tolist())

    def _check_unbuffered(self, rows: np.ndarray | None, what: str) -> None:
        if self._filled <= self._cursor:
            return
        wanted = set(range(len(self._gens))) if rows is None else set(rows.tolist())
        if not wanted <= self._stale:
            raise RuntimeError(
                f"{what} while normal numbers are buffered for these worlds: the draw would come "
                "out of stream order (the step may draw only normal numbers)"
            )

    # ----------------------------------------------------------- draws
    def _split(self, size: int | Sequence[int] | None) -> tuple[tuple[int, ...], tuple[int, ...]]:
        if size is None:
            raise TypeError("a BatchedGenerator draw needs size=(num_worlds, ...)")
        shape = _shape(size)
        if not shape or shape[0] != len(self._gens):
            raise ValueError(f"size {shape} must start with the number of worlds {len(self._gens)}")
        return shape, shape[1:]

    def random(self, size: int | Sequence[int] | None = None) -> np.ndarray:
        """Uniform numbers in ``[0, 1)``, row ``b`` from world ``b``'s stream."""
        shape, _rest = self._split(size)
        out = np.empty(shape)
        if self._array:
            draw_uniform(self._words, self._rows, out.reshape(len(self._gens), -1))
            return out
        self._check_unbuffered(None, "random()")
        for g, row in zip(self._gens, out.reshape(len(self._gens), -1), strict=True):
            g.random(out=row)
        return out

    def uniform(self, low: float = 0.0, high: float = 1.0, size: int | Sequence[int] | None = None) -> np.ndarray:
        """Uniform numbers in ``[low, high)`` (scalar bounds), row ``b`` from world ``b``'s stream."""
        # Generator.uniform(low, high) is low + (high - low) * random(), number by number.
        u = self.random(size)
        return np.add(low, np.multiply(high - low, u, out=u), out=u)

    def standard_normal(self, size: int | Sequence[int] | None = None) -> np.ndarray:
        """Standard normal numbers, row ``b`` from world ``b``'s stream."""
        shape, rest = self._split(size)
        n = math.prod(rest)
        if self._array:
            out = np.empty(shape)
            draw_normal(self._words, self._rows, out.reshape(len(self._gens), n))
            return out
        if self._buffer_size == 0 or len(self._gens) == 0:
            out = np.empty(shape)
            for g, row in zip(self._gens, out.reshape(len(self._gens), n), strict=True):
                g.standard_normal(out=row)
            return out
        if self._cursor + n > self._filled:
            self._refill(n)
        block = self._buf[:, self._cursor : self._cursor + n]
        self._cursor += n
        return block.reshape(shape)

    def normal(
        self, loc: float | np.ndarray = 0.0, scale: float | np.ndarray = 1.0, size: int | Sequence[int] | None = None
    ) -> np.ndarray:
        """Normal numbers ``loc + scale * z``, as ``Generator.normal`` computes them, ``z`` from world ``b``'s stream."""
        z = self.standard_normal(size)
        return np.add(loc, np.multiply(scale, z))

    def _refill(self, n: int) -> None:
        """Move the unused normals to the front and draw more, one call per world."""
        if self._stale:
            raise RuntimeError("refill_rows() must follow set_generators() before the next normal draw")
        keep = self._filled - self._cursor
        width = max(self._buffer_size, n + keep)
        if width != self._buf.shape[1]:
            buf = np.empty((len(self._gens), width))
            buf[:, :keep] = self._buf[:, self._cursor : self._filled]
            self._buf = buf
        elif keep:
            self._buf[:, :keep] = self._buf[:, self._cursor : self._filled].copy()
        for g, row in zip(self._gens, self._buf, strict=True):
            g.standard_normal(out=row[keep:])
        self._cursor, self._filled = 0, width


#: What the core accepts as its source of randomness.
RandomSource = np.random.Generator | BatchedGenerator


def rows_of(rng: RandomSource, rows: np.ndarray) -> RandomSource:
    """The generator for the worlds ``rows`` of a batch.

    A :class:`BatchedGenerator` narrows to those worlds' streams; a plain
    generator is shared by all worlds and is returned as it is.
    """
    if isinstance(rng, BatchedGenerator):
        return rng.take(rows)
    return rng
