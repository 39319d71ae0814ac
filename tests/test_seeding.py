"""Batched reseeding: each restarted generator equals a fresh ``np.random.default_rng(seed)``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_capture_env.core import seeding
from auv_capture_env.core.random import BatchedGenerator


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
    assert seeding.pcg64_states(seeds) == [
        (int(s["state"]["state"]), int(s["state"]["inc"])) for s in map(fresh_state, seeds.tolist())
    ]


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="non-negative"):
        seeding.pcg64_states(np.array([3, -1]))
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
