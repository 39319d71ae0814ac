"""Shared fixtures and the hypothesis profile of the suite."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

_TESTS = Path(__file__).resolve().parent
_ROOT = _TESTS.parent
# The package is used from the checkout (no install needed), and helpers.py
# next to this file is importable from every test module.
for _path in (str(_ROOT), str(_TESTS)):
    if _path not in sys.path:
        sys.path.insert(0, _path)

import helpers  # noqa: E402

try:  # hypothesis keeps a small cache; keep it under tests/ (git-ignored) instead of the repository root
    from hypothesis.configuration import set_hypothesis_home_dir

    set_hypothesis_home_dir(str(_TESTS / ".hypothesis"))
except ImportError:  # pragma: no cover - older or newer hypothesis
    pass

# deadline=None: the first example pays numpy/scipy warm-up. No example
# database: the suite writes nothing outside tests/.
settings.register_profile(
    "auv",
    deadline=None,
    max_examples=50,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    print_blob=True,
)
# A longer hunt on demand: HYPOTHESIS_PROFILE=thorough python -m pytest tests
settings.register_profile("thorough", parent=settings.get_profile("auv"), max_examples=400)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "auv"))


@pytest.fixture
def small_config() -> dict:
    """Keyword sections of a small, fast config (4 AUVs, 6 static and 2 moving obstacles)."""
    return helpers.merge(helpers.SMALL)


@pytest.fixture
def open_water() -> dict:
    """Keyword sections of a config without obstacles or current."""
    return helpers.merge(helpers.OPEN_WATER)


@pytest.fixture
def small_env(small_config):
    """A parallel env of :func:`small_config`, closed after the test."""
    env = helpers.make_env(small_config)
    yield env
    env.close()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator for test-side randomness."""
    return np.random.default_rng(12345)


@pytest.fixture
def rollout():
    """The :func:`helpers.rollout` helper: ``rollout(env, policy_fn, steps, seed=None)``."""
    return helpers.rollout
