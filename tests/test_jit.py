"""The compiled kernels give the numpy reference's results bit for bit.

Each kernel is checked against the numpy code it replaces on random worlds
(hypothesis), then whole rollouts are compared with the kernels on and off
(``jit.ENABLED`` is read at every call, so flipping it switches paths).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import STOCHASTIC, deep_equal, make_env, merge, random_policy, rollout
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_capture_env.core import jit
from auv_capture_env.core.params import SensorParams, WorkspaceParams
from auv_capture_env.core.sensors import beam_angles, sonar_ranges
from auv_capture_env.vector import AUVCaptureVectorEnv
from auv_capture_env.vector.infos import final_metrics_of

pytestmark = pytest.mark.skipif(not jit.ENABLED, reason="numba missing or AUV_CAPTURE_JIT=0")

WORKSPACE = WorkspaceParams()


def bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    """Same shape, dtype and bytes (so -0.0 differs from 0.0, and NaN payloads count)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def python_output(code: str, jit_setting: str | None = None, **variables: str) -> str:
    """What ``python -c code`` prints, with ``AUV_CAPTURE_JIT`` set to ``jit_setting`` (unset for None).

    ``variables`` are set in the child's environment; the cache-folder ones not named are unset.
    """
    cache_keys = {"AUV_CAPTURE_JIT", "AUV_CAPTURE_CACHE_DIR", "NUMBA_CACHE_DIR", "XDG_CACHE_HOME"}
    env = {k: v for k, v in os.environ.items() if k not in cache_keys}
    if jit_setting is not None:
        env["AUV_CAPTURE_JIT"] = jit_setting
    env.update(variables)
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout.strip()


@pytest.fixture
def reference(monkeypatch: pytest.MonkeyPatch):
    """A context switch: ``with reference(): ...`` runs the numpy code."""

    class Switch:
        def __enter__(self) -> None:
            monkeypatch.setattr(jit, "ENABLED", False)

        def __exit__(self, *exc: object) -> None:
            monkeypatch.setattr(jit, "ENABLED", True)

    return Switch


def random_world(seed: int, n: int, circles: int, near_walls: bool):
    rng = np.random.default_rng(seed)
    lo, hi = (0.0, 300.0) if near_walls else (70.0, 230.0)
    x, y = rng.uniform(lo, hi, (2, 1, n))
    heading = rng.uniform(-np.pi, np.pi, (1, n))
    cx, cy = rng.uniform(0, 300, (2, 1, circles))
    # Some circles right on top of AUVs (wrecks resting against obstacles), some far.
    cx[0, : min(n, circles)] = x[0, : min(n, circles)] + rng.uniform(-3, 3, min(n, circles))
    r2 = np.broadcast_to(rng.uniform(1, 12, (1, 1, circles)) ** 2, (1, n, circles)).copy()
    if circles:
        r2[0, rng.integers(0, n), rng.integers(0, circles)] = -np.inf
    return rng, x, y, heading, cx, cy, r2


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 8),
    circles=st.integers(0, 40),
    beams=st.integers(1, 17),
    near_walls=st.booleans(),
    some_dead=st.booleans(),
    shared_radii=st.booleans(),
)
def test_sonar_kernel_matches_numpy(seed, n, circles, beams, near_walls, some_dead, shared_radii):
    rng, x, y, heading, cx, cy, r2 = random_world(seed, n, circles, near_walls)
    if shared_radii:  # one (B, C) radius row for every AUV instead of (B, N, C)
        r2 = np.abs(r2[:, 0, :])
    params = SensorParams(num_beams=beams, sonar_range=float(rng.uniform(10, 120)))
    alive = np.ones((1, n), dtype=bool)
    if some_dead:
        alive[0, 0] = False
    compiled = sonar_ranges(x, y, heading, cx, cy, r2, params, WORKSPACE, alive=alive)
    jit.ENABLED = False
    try:
        expected = sonar_ranges(x, y, heading, cx, cy, r2, params, WORKSPACE, alive=alive)
    finally:
        jit.ENABLED = True
    assert bits_equal(compiled, expected)
    assert beam_angles(params).shape == (beams,)


def _import_every_kernel() -> None:
    # Kernels register when their module is imported; the env imports all of them.
    import auv_capture_env.env.transition  # noqa: F401


_import_every_kernel()


def _copies(args: tuple) -> tuple:
    return tuple(a.copy() if isinstance(a, np.ndarray) else a for a in args)


def _outputs(result) -> list[np.ndarray]:
    return [np.asarray(r) for r in (result if isinstance(result, tuple) else (result,))]


def test_every_kernel_module_is_registered():
    names = {name.rsplit(".", 1)[-1] for name in jit.KERNELS}
    expected = {
        "sonar_dense",
        "swept_dense",
        "resolve_contacts_kernel",
        "assign_batch",
        "hold_points",
        "advance_records",
        "steer",
        "reflect_in_box",
        "clear_of",
        "first_valid",
        "moving_candidates",
        "geometry_arrays",
        "observation_vectors",
        "reward_parts_kernel",
        "episode_end",
        "seeded_words",
        "draw_uniform",
        "draw_normal",
        "seed_sequence_words",
    }
    assert expected <= names


@pytest.mark.parametrize("name", sorted(jit.KERNELS))
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_registered_kernel_equals_its_numpy_reference(name, seed):
    # Every registered kernel, on arguments its own example draws: the results, and what it
    # writes into its arguments, bit for bit those of the numpy reference.
    k = jit.KERNELS[name]
    args = k.example(np.random.default_rng(seed))
    compiled_args, reference_args = _copies(args), _copies(args)
    compiled = _outputs(k.compiled(*compiled_args))
    expected = _outputs(k.reference(*reference_args))
    assert len(compiled) == len(expected)
    for got, want in zip(compiled, expected, strict=True):
        assert bits_equal(got, want)
    for got, want in zip(compiled_args, reference_args, strict=True):
        if isinstance(got, np.ndarray):
            assert bits_equal(got, want)
    if k.parallel:  # the threaded compilation too, on all of numba's threads
        threaded_args = _copies(args)
        threaded = _outputs(k.compiled_parallel(*threaded_args))
        for got, want in zip(threaded, expected, strict=True):
            assert bits_equal(got, want)
        for got, want in zip(threaded_args, reference_args, strict=True):
            if isinstance(got, np.ndarray):
                assert bits_equal(got, want)


def test_the_world_loops_are_parallel_kernels():
    parallel = {name.rsplit(".", 1)[-1] for name, k in jit.KERNELS.items() if k.parallel}
    assert parallel == {"swept_dense", "sonar_dense", "advance_records", "observation_vectors"}
    with pytest.raises(TypeError, match="not a parallel kernel"):
        _ = jit.KERNELS["auv_capture_env.core.capture.hold_points"].compiled_parallel


def test_threads_run_parallel_kernels_threaded_only_on_large_batches():
    k = jit.KERNELS["auv_capture_env.core.records.advance_records"]
    calls = []
    threaded = k.compiled_parallel
    k._compiled_parallel = lambda *a: calls.append(a[0].shape[0]) or threaded(*a)
    try:
        small = k.example(np.random.default_rng(0))
        large = tuple(np.repeat(a, jit.MIN_PARALLEL_WORLDS, axis=0) if _batched(a, small) else a for a in small)
        k(*_copies(large))  # outside a threads block: serial
        with jit.threads(1):
            k(*_copies(large))
        assert calls == []
        if jit.max_threads() > 1:
            with jit.threads(2):
                k(*_copies(small))  # fewer worlds than MIN_PARALLEL_WORLDS: serial
                k(*_copies(large))
            assert calls == [large[0].shape[0]]
    finally:
        k._compiled_parallel = threaded


def _batched(a: object, example: tuple) -> bool:
    """Whether ``a`` is an array whose first axis is the example's world count."""
    return isinstance(a, np.ndarray) and a.ndim >= 1 and a.shape[0] == example[0].shape[0] and a.ndim >= 2


@pytest.mark.parametrize("count", [0, -1, 1.5, True, "2", 10**6])
def test_threads_refuses_a_bad_count(count):
    with pytest.raises(ValueError, match="threads must be an int from 1 to"), jit.threads(count):
        pass
    with pytest.raises(ValueError, match="threads must be an int from 1 to"):
        AUVCaptureVectorEnv(2, threads=count)


FORK_AFTER_THREADS = """
import multiprocessing as mp, warnings
import numpy as np
from auv_capture_env.vector import AUVCaptureVectorEnv

def run(threads):
    env = AUVCaptureVectorEnv(160, threads=threads, max_steps=30)
    obs, _ = env.reset(seed=1)
    for k in range(12):
        obs, *_ = env.step(np.full((160, 4, 2), 0.3 * (k % 3 - 1), np.float32))
    return obs.tobytes()

def child(_):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = run(2)
    return out, any("forked after numba's OpenMP threads" in str(w.message) for w in caught)

if __name__ == "__main__":
    parent = run(2)  # starts the thread pool
    import numba
    with mp.get_context("fork").Pool(1) as pool:
        out, warned = pool.apply_async(child, (0,)).get(timeout=120)
    assert out == parent
    print(numba.threading_layer(), warned)
"""


@pytest.mark.skipif(jit.max_threads() < 2 or sys.platform == "win32", reason="needs two numba threads and fork")
@pytest.mark.parametrize("layer", ["", "omp"])
def test_a_child_forked_after_threads_started_still_steps(tmp_path, layer):
    # workqueue (our default) is fork-safe. GNU OpenMP aborts a forked child that starts threads
    # after its parent did; ours falls back to the serial loop there (same results) and warns.
    script = tmp_path / "fork_after_threads.py"
    script.write_text(FORK_AFTER_THREADS)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    if layer:
        env["NUMBA_THREADING_LAYER"] = layer
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=300, check=False, env=env
    )
    if layer == "omp" and done.returncode != 0 and "No threading layer could be loaded" in done.stderr:
        pytest.skip("numba has no OpenMP layer here")
    assert done.returncode == 0, done.stderr
    used, warned = done.stdout.split()
    assert used == (layer or jit.THREADING_LAYER)
    assert warned == ("True" if used == "omp" else "False")


LAYER_OF_A_THREADED_STEP = """
import numpy as np
import numba
from auv_capture_env.vector import AUVCaptureVectorEnv
env = AUVCaptureVectorEnv(128, threads=2)
env.reset(seed=0)
env.step(np.zeros((128, env.num_agents, 2)))
print(numba.threading_layer())
"""


@pytest.mark.skipif(jit.max_threads() < 2, reason="needs two numba threads")
def test_the_threaded_kernels_use_workqueue_unless_numba_is_told_otherwise():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    run = subprocess.run(
        [sys.executable, "-c", LAYER_OF_A_THREADED_STEP], env=env, capture_output=True, text=True, check=False
    )
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "workqueue" == jit.THREADING_LAYER
    # A layer set in numba's own config before the first threaded step is left alone.
    code = "from numba.core import config; config.THREADING_LAYER = 'omp'\n" + LAYER_OF_A_THREADED_STEP
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False)
    if "No threading layer could be loaded" not in run.stderr:
        assert run.returncode == 0, run.stderr
        assert run.stdout.strip() == "omp"


def test_threads_block_restores_the_count():
    with jit.threads(1):
        assert jit._local.count == 1
    assert getattr(jit._local, "count", 1) == 1


def test_a_kernel_dispatches_on_enabled(reference):
    k = next(iter(jit.KERNELS.values()))
    args = k.example(np.random.default_rng(0))
    calls = []
    original = k.reference
    k.reference = lambda *a: calls.append(1) or original(*a)
    try:
        k(*_copies(args))
        assert calls == []
        with reference():
            k(*_copies(args))
        assert calls == [1]
    finally:
        k.reference = original


def test_kernels_register_once():
    k = next(iter(jit.KERNELS.values()))
    with pytest.raises(ValueError, match="registered twice"):
        jit.kernel(reference=k.reference, example=k.example)(k.loop)


ROLLOUT_CONFIGS = {
    "default": {},
    "paper_static_current": {"scenario": "paper_static_current"},
    "random_medium": {"scenario": "random_medium"},
    "stochastic": STOCHASTIC,  # noise, vortex current, a walking target
}


def _records(cfg: dict, seed: int):
    env = make_env(merge(cfg, {"max_steps": 80}))
    return rollout(env, random_policy(np.random.default_rng(seed + 1)), 250, seed=seed)


@pytest.mark.parametrize("name", list(ROLLOUT_CONFIGS))
def test_rollouts_identical_with_and_without_kernels(name, reference):
    compiled = _records(ROLLOUT_CONFIGS[name], seed=7)
    with reference():
        expected = _records(ROLLOUT_CONFIGS[name], seed=7)
    assert len(compiled) == len(expected)
    collisions = 0
    for t, (a, b) in enumerate(zip(compiled, expected, strict=True)):
        assert a.kind == b.kind, f"record {t}"
        for agent in b.observations:
            assert bits_equal(a.observations[agent], b.observations[agent]), f"record {t}, {agent}"
        assert a.rewards == b.rewards, f"record {t}"
        assert deep_equal(a.infos, b.infos), f"record {t}"
        collisions += sum(bool(info.get("collided")) for info in b.infos.values())
    assert collisions > 0  # the contact paths were exercised


def _vector_run(num_envs: int, threads: int = 1) -> list[np.ndarray]:
    venv = AUVCaptureVectorEnv(num_envs, max_steps=60, threads=threads)
    obs, _ = venv.reset(seed=3)
    rng = np.random.default_rng(0)
    out = [obs]
    for _ in range(120):
        actions = rng.uniform(-1, 1, (num_envs, venv.num_agents, 2)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(actions)
        out += [obs, rew, term, trunc, info["collided"], info["reward_parts"]["progress"], info["final_observation"]]
        ended = np.flatnonzero(info["_final_metrics"])
        out += [np.array([repr(m) for m in final_metrics_of(info["final_metrics"], ended)])]
    return out


@pytest.mark.skipif(jit.max_threads() < 2, reason="numba has a single thread here")
def test_vector_env_identical_on_any_number_of_threads():
    num_envs = 2 * jit.MIN_PARALLEL_WORLDS
    serial = _vector_run(num_envs)
    threaded = _vector_run(num_envs, threads=2)
    assert all(bits_equal(np.asarray(a), np.asarray(b)) for a, b in zip(serial, threaded, strict=True))


@pytest.mark.parametrize("num_envs", [8, 96])  # every pair tested (8 worlds) and culled (96)
def test_vector_env_identical_with_and_without_kernels(num_envs, reference):
    compiled = _vector_run(num_envs)
    with reference():
        expected = _vector_run(num_envs)
    assert all(bits_equal(np.asarray(a), np.asarray(b)) for a, b in zip(compiled, expected, strict=True))


def test_environment_variable_turns_the_kernels_off():
    code = "from auv_capture_env.core import jit; print(jit.ENABLED)"
    assert python_output(code, jit_setting="0") == "False"


def test_missing_numba_falls_back_to_numpy_with_a_warning():
    code = (
        "import sys, warnings\n"
        "sys.modules['numba'] = None  # makes `import numba` fail\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    from auv_capture_env.core import jit\n"
        "print(jit.ENABLED, any('numpy reference' in str(w.message) for w in caught))\n"
    )
    assert python_output(code) == "False True"


# One step of the env in a fresh process (compiles the kernels), then a print of what a test asks.
# One kernel compiled and run through the registry (every kernel goes through the same
# jit._compile): a whole env step would compile all fifteen, about 10 s with an empty cache.
ONE_KERNEL = (
    "import numpy as np\n"
    "from auv_capture_env.core import jit, sensors\n"
    "kernel = jit.KERNELS['auv_capture_env.core.sensors.sonar_dense']\n"
    "kernel.compiled(*kernel.example(np.random.default_rng(0)))\n"
)
SONAR = "jit.KERNELS['auv_capture_env.core.sensors.sonar_dense'].compiled"
CACHE_PROBE = ONE_KERNEL + f"print(jit.kernel_cache_dir(), {SONAR}._cache._cache_path)\n"


def test_kernels_compile_without_a_writable_cache():
    # No cache locator at all, as for a read-only install without a home directory: compile in memory.
    caching = pytest.importorskip("numba.core.caching")
    if not hasattr(getattr(caching, "CacheImpl", None), "_locator_classes"):
        pytest.skip("this numba keeps its cache locators elsewhere")
    code = "import numba.core.caching as caching\ncaching.CacheImpl._locator_classes = []\n" + ONE_KERNEL
    assert python_output(code + "print(jit.ENABLED)\n") == "True"


def test_the_kernel_cache_lives_in_the_user_cache_folder_not_in_the_package(tmp_path):
    # Cache files beside the package outlive `pip uninstall` and shadow a later editable install.
    folder, path = python_output(CACHE_PROBE, XDG_CACHE_HOME=str(tmp_path)).split()
    assert Path(folder) == tmp_path / "auv_capture_env" / "numba"
    assert Path(path).is_relative_to(folder)
    assert list(Path(folder).rglob("*.nbi")), "the kernels were not cached"
    package = Path(jit.__file__).resolve().parents[1]
    assert not Path(path).is_relative_to(package)


def test_the_kernel_cache_folder_can_be_chosen(tmp_path):
    folder, path = python_output(CACHE_PROBE, AUV_CAPTURE_CACHE_DIR=str(tmp_path / "kernels")).split()
    assert Path(folder) == tmp_path / "kernels" and Path(path).is_relative_to(folder)


def test_a_cache_folder_that_cannot_be_made_compiles_in_memory(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")  # a folder cannot be made inside a file, not even by root
    code = ONE_KERNEL + f"print(jit.kernel_cache_dir(), jit.ENABLED, type({SONAR}._cache).__name__)\n"
    assert python_output(code, AUV_CAPTURE_CACHE_DIR=str(blocker / "sub")) == "None True NullCache"
