"""Batched reseeding: each restarted generator equals a fresh ``np.random.default_rng(seed)``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_capture_env.core import seeding
from auv_capture_env.core.pcg64 import words_of
from auv_capture_env.core.random import BatchedGenerator, rows_of


def fresh_state(seed: int) -> dict:
    return np.random.default_rng(seed).bit_generator.state


def test_the_batched_hash_matches_the_installed_numpy():
    assert seeding.VERIFIED


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 2**32 - 1), min_size=1, max_size=40))
def test_reseeded_generators_equal_fresh_default_rng(seeds):
    generators = [np.random.default_rng(123) for _ in seeds]
    for g in generators:
        g.random(3)  # a used stream, with a buffered 32-bit half
        g.integers(0, 10, dtype=np.uint32)
    seeding.reseed(generators, np.array(seeds))
    for g, s in zip(generators, seeds, strict=True):
        assert g.bit_generator.state == fresh_state(s)
        reference = np.random.default_rng(s)
        np.testing.assert_array_equal(g.random(4), reference.random(4))
        np.testing.assert_array_equal(g.standard_normal(4), reference.standard_normal(4))


def test_seeds_of_several_words_take_the_default_rng_path():
    seeds = np.array([7, 2**32, 2**40 + 3, 2**62, 0])
    expected = [words_of(int(s["state"]["state"]), int(s["state"]["inc"])) for s in map(fresh_state, seeds.tolist())]
    assert [tuple(w) for w in seeding.pcg64_words(seeds).tolist()] == expected


@settings(max_examples=40, deadline=None)
@given(
    seeds=st.lists(st.integers(0, 2**32 - 1), min_size=1, max_size=12),
    sizes=st.lists(st.integers(0, 30), min_size=1, max_size=5),
    normals=st.integers(0, 3),
)
def test_array_held_streams_equal_the_generators_own(seeds, sizes, normals):
    # reseed_rows keeps the states in an array and random() draws from it; any other draw
    # (normal numbers, a narrowed view, the generators themselves) sees the same streams.
    b = len(seeds)
    held = BatchedGenerator([np.random.default_rng(0) for _ in seeds], buffer_size=4)
    held.reseed_rows(np.arange(b), np.array(seeds))
    fresh = [np.random.default_rng(s) for s in seeds]
    for k, size in enumerate(sizes):
        view = held.take(np.arange(b)) if k % 2 else rows_of(held, np.arange(b))
        np.testing.assert_array_equal(view.random((b, size)), np.stack([g.random(size) for g in fresh]))
    held.refill_rows(np.arange(b))
    if normals:
        got = held.standard_normal((b, normals))
        np.testing.assert_array_equal(got, np.stack([g.standard_normal(normals) for g in fresh]))
    if held.uses_state_array:  # nothing drawn ahead: the generators end where the fresh ones do
        for g, f in zip(held.generators, fresh, strict=True):
            assert g.bit_generator.state == f.bit_generator.state


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="non-negative"):
        seeding.pcg64_words(np.array([3, -1]))
    with pytest.raises(ValueError, match="2 generators but 1 seeds"):
        seeding.reseed([np.random.default_rng(0), np.random.default_rng(1)], np.array([1]))
    with pytest.raises(TypeError, match="PCG64"):
        seeding.reseed([np.random.Generator(np.random.SFC64(0))], np.array([1]))


def test_batched_generator_reseed_rows_is_set_generators_with_fresh_ones():
    seeds = np.arange(4) + 100
    a = BatchedGenerator([np.random.default_rng(s) for s in seeds], buffer_size=8)
    b = BatchedGenerator([np.random.default_rng(s) for s in seeds], buffer_size=8)
    for g in (a, b):
        g.standard_normal((4, 3))
    a.reseed_rows([1, 3], np.array([7, 9]))
    b.set_generators([1, 3], [np.random.default_rng(7), np.random.default_rng(9)])
    for g in (a, b):
        g.take([1, 3]).random((2, 5))
        g.refill_rows([1, 3])
    np.testing.assert_array_equal(a.standard_normal((4, 20)), b.standard_normal((4, 20)))
