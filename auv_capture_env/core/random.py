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

The step draws only normal numbers (random-walk obstacles and target, sonar
and current noise), a fixed count per world and step. So instead of asking B
generators for a few numbers each step (a Python loop over worlds in the hot
path), :class:`BatchedGenerator` draws ``buffer_size`` standard normals per
world at a time into a ``(B, buffer_size)`` block and serves the step's calls
as slices of it: the loop over worlds runs once per refill.

Rejection sampling at reset redraws only the worlds still missing a valid
layout; the core narrows the generator to those rows with :func:`rows_of`.

A restart draws only uniform numbers (the layout), in a handful of calls of
a few dozen numbers per world. :meth:`BatchedGenerator.reseed_rows` therefore
keeps the new episodes' PCG64 states in one array instead of setting them
into the generators, and :meth:`~BatchedGenerator.random` draws from that
array for all the worlds in one compiled loop
(:func:`~auv_capture_env.core.pcg64.draw_uniform`, numpy's arithmetic). Each
state is written back into its generator before anything else draws from it
(a normal number, :meth:`~BatchedGenerator.refill_rows`, the
:attr:`~BatchedGenerator.generators`), so every stream is the one its
generator alone would give. Without the compiled kernels the states go into
the generators at once, as before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_capture_env.core import jit
from auv_capture_env.core.pcg64 import draw_uniform, state_dict
from auv_capture_env.core.seeding import check_pcg64, pcg64_words, reseed

__all__ = ["BatchedGenerator", "RandomSource", "rows_of"]

_DEFAULT_BUFFER = 1024


def _shape(size: int | Sequence[int]) -> tuple[int, ...]:
    return (int(size),) if isinstance(size, (int, np.integer)) else tuple(int(s) for s in size)


class BatchedGenerator:
    """One ``np.random.Generator`` per world, drawn batch-first.

    Implements the methods the core calls on its generator (``random``,
    ``uniform``, ``normal``, ``standard_normal``) for sizes whose first axis
    is the number of worlds of this generator.

    Args:
        generators: World ``b``'s generator at index ``b``.
        buffer_size: Standard normals drawn per world and refill; ``0`` draws
            every call directly from the generators (one call per world).
    """

    def __init__(self, generators: Sequence[np.random.Generator], buffer_size: int = _DEFAULT_BUFFER) -> None:
        self._gens = list(generators)
        if buffer_size < 0:
            raise ValueError(f"buffer_size must be >= 0, got {buffer_size}")
        self._buffer_size = int(buffer_size)
        # PCG64 states of reseeded worlds not yet written into their generators: row
        # self._rows[b] of self._words holds world b's state while self._raw at that row is
        # set. take() shares both arrays with the narrowed generator.
        self._words = np.zeros((len(self._gens), 4), dtype=np.uint64)
        self._raw = np.zeros(len(self._gens), dtype=bool)
        self._rows = np.arange(len(self._gens), dtype=np.int64)
        # Buffered normals: columns [cursor, filled) of every row are drawn but
        # not yet used; each generator's state is just past its row's column filled - 1.
        self._buf = np.empty((len(self._gens), 0))
        self._cursor = 0
        self._filled = 0
        # Worlds given new generators whose buffer rows are not yet redrawn.
        self._stale: set[int] = set()

    @property
    def generators(self) -> list[np.random.Generator]:
        """The worlds' generators (a copy of the list), each in its world's current state."""
        self._write_back(np.arange(len(self._gens)))
        return list(self._gens)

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
        """An unbuffered generator of the worlds ``rows`` (sharing their generators).

        Raises:
            RuntimeError: Those worlds have buffered normals not yet used:
                drawing from their generators now would skip them.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        self._check_unbuffered(rows, "take()")
        taken = BatchedGenerator([self._gens[i] for i in rows], buffer_size=0)
        taken._words, taken._raw, taken._rows = self._words, self._raw, self._rows[rows]
        return taken

    def set_generators(self, rows: np.ndarray | Sequence[int], generators: Sequence[np.random.Generator]) -> None:
        """Give the worlds ``rows`` new generators (a new episode's seeds); their buffered normals are dropped.

        Call :meth:`refill_rows` once the draws of their reset are done, so the
        buffer continues each new stream where the reset left it.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        if len(rows) != len(generators):
            raise ValueError(f"{len(rows)} rows but {len(generators)} generators")
        for i, g in zip(rows.tolist(), generators, strict=True):
            self._gens[i] = g
        self._raw[self._rows[rows]] = False  # the new generators hold their states
        self._stale |= set(rows.tolist())

    def reseed_rows(self, rows: np.ndarray | Sequence[int], seeds: np.ndarray) -> None:
        """Restart the generators of worlds ``rows`` as ``np.random.default_rng(seeds)`` would (a new episode).

        The same as :meth:`set_generators` with new ``default_rng`` generators,
        without building them (:func:`~auv_capture_env.core.seeding.reseed`);
        :meth:`refill_rows` must follow as there.
        """
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        if len(rows) != len(seeds):
            raise ValueError(f"{len(rows)} rows but {len(seeds)} seeds")
        generators = [self._gens[i] for i in rows.tolist()]
        if jit.ENABLED:  # keep the states in the array until something else than random() draws
            check_pcg64(generators)
            self._words[self._rows[rows]] = pcg64_words(seeds)
            self._raw[self._rows[rows]] = True
        else:
            reseed(generators, seeds)
        self._stale |= set(rows.tolist())

    def refill_rows(self, rows: np.ndarray | Sequence[int]) -> None:
        """Redraw the unused buffered normals of ``rows`` from their generators' current state."""
        rows = np.asarray(rows, dtype=np.int64).reshape(-1)
        self._write_back(rows)
        if self._filled > self._cursor:
            for i in rows.tolist():
                self._gens[i].standard_normal(out=self._buf[i, self._cursor : self._filled])
        self._stale -= set(rows.tolist())

    def _write_back(self, worlds: np.ndarray) -> None:
        """Put the array-held states of ``worlds`` (indices of this generator's worlds) into their generators."""
        if not np.logical_or.reduce(self._raw):  # the common case: nothing held (every step's normal draws)
            return
        rows = self._rows[worlds]
        held = self._raw[rows]
        if held.any():
            for world, row in zip(worlds[held].tolist(), rows[held].tolist(), strict=True):
                self._gens[world].bit_generator.state = state_dict(self._words[row])
            self._raw[rows[held]] = False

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
        """Uniform numbers in ``[0, 1)``, row ``b`` from world ``b``'s generator."""
        shape, _rest = self._split(size)
        self._check_unbuffered(None, "random()")
        out = np.empty(shape)
        if len(self._gens) and jit.ENABLED and bool(np.logical_and.reduce(self._raw[self._rows])):
            draw_uniform(self._words, self._rows, out.reshape(len(self._gens), -1))
            return out
        self._write_back(np.arange(len(self._gens)))
        for g, row in zip(self._gens, out.reshape(len(self._gens), -1), strict=True):
            g.random(out=row)
        return out

    def uniform(self, low: float = 0.0, high: float = 1.0, size: int | Sequence[int] | None = None) -> np.ndarray:
        """Uniform numbers in ``[low, high)`` (scalar bounds), row ``b`` from world ``b``'s generator."""
        # Generator.uniform(low, high) is low + (high - low) * random(), number by number.
        u = self.random(size)
        return np.add(low, np.multiply(high - low, u, out=u), out=u)

    def standard_normal(self, size: int | Sequence[int] | None = None) -> np.ndarray:
        """Standard normal numbers, row ``b`` from world ``b``'s stream (served from the buffer)."""
        shape, rest = self._split(size)
        n = math.prod(rest)
        self._write_back(np.arange(len(self._gens)))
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
