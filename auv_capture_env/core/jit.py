"""Compiled kernels for the hot parts of a step (numba), each registered with the numpy code it equals bit for bit.

At small batch sizes (the B = 1 PettingZoo env) a step costs what its numpy
calls cost, not what its arithmetic costs: the sonar's ray test and the
swept collision test alone were some forty small array operations over
``(B, N, beams, C)`` and ``(B, N, C)`` pairs. A kernel does the arithmetic
of the numpy code it replaces in one compiled loop, with the same
floating-point operations in the same order and without fast-math, so its
results are bit-identical to that code, which stays as the reference.

Every kernel is declared once, next to its reference, with :func:`kernel`::

    @kernel(reference=hold_points_numpy, example=_hold_example)
    def hold_points(auv_x, auv_y, ...):  # plain loops, compiled by numba
        ...

which puts it in :data:`KERNELS`. Calling the :class:`Kernel` runs the
compiled loop when :data:`ENABLED`, else the reference, with the same
arguments and the same results; ``tests/test_jit.py`` draws arguments from
each kernel's ``example`` and checks the two bit for bit, so a kernel cannot
be registered without the test that holds it to its reference.

The kernels are used when numba is installed and the environment variable
``AUV_CAPTURE_JIT`` is not ``0``; otherwise the references run, with the
same results, more slowly. :data:`ENABLED` says which, and is read at every
call. numba is imported, and each kernel compiled (or loaded from the disk
cache), at the kernel's first call, not when this package is imported.

A kernel whose outer loop runs over the worlds (``for w in prange(b)``, with
:data:`prange` from this module: plain ``range`` until numba compiles it) may
be registered with ``parallel=True``. It is then also compiled with numba's
``parallel=True``, and that version runs on several threads inside a
:func:`threads` block (the vector env's ``threads`` argument) for batches of
at least :data:`MIN_PARALLEL_WORLDS` worlds. Each world's arithmetic is the
same on any thread, so the results are bit-identical to the serial loop's;
the bit-equality test checks the threaded version too. Outside such a block
every kernel runs serially, so the B = 1 env and code that forks never start
numba's thread pool.

The threads come from numba's ``workqueue`` threading layer, chosen here at
the first threaded call (:data:`THREADING_LAYER`) unless numba's layer is
set by the user (``NUMBA_THREADING_LAYER``) or already running. Its
workers sleep on a condition variable between calls. numba's default on
Linux is its OpenMP layer, whose GNU libgomp threads spin after each call
(``OMP_WAIT_POLICY`` unset): with another process busy on one of two cores
the spinning workers and the calling thread fight for the free one, and
``threads=2`` ran 14x slower than one thread. libgomp reads its wait policy
once, when it is loaded, and torch loads its own copy (the same ``soname``,
so numba would share torch's pool and torch's policy): only a layer picked
at run time is the same whatever the process imported first. ``workqueue``
is also fork-safe. It is not thread-safe (two Python threads launching at
once abort the process), so the threaded kernels take a lock. To use
OpenMP anyway, set ``NUMBA_THREADING_LAYER=omp`` and
``OMP_WAIT_POLICY=PASSIVE`` before numba or torch is imported.

Compiled code is cached on disk, so only the first run on a machine pays
the compilation (about two seconds). The cache lives outside the installed
package (:func:`kernel_cache_dir`: ``AUV_CAPTURE_CACHE_DIR``, else
``NUMBA_CACHE_DIR``, else the user's cache folder), never beside this file:
files that pip did not install would outlive ``pip uninstall`` in
``site-packages`` and shadow a later editable install as a namespace
package. Without a writable cache folder the kernels are compiled in every
process.
"""

from __future__ import annotations

import importlib.util
import os
import sys
import threading
import types
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "ENABLED",
    "KERNELS",
    "MIN_PARALLEL_WORLDS",
    "THREADING_LAYER",
    "Kernel",
    "check_thread_count",
    "kernel",
    "kernel_cache_dir",
    "max_threads",
    "prange",
    "threads",
]

#: The loop of a ``parallel=True`` kernel iterates over the worlds with this; numba's
#: ``prange`` replaces it in the kernel's module when the kernel is compiled.
prange = range

MIN_PARALLEL_WORLDS = 128
"""Smallest batch on which a :func:`threads` block runs a parallel kernel threaded.

Below it, starting the threads costs more than they save, and the serial
loop runs instead. On the 2-core machine of the performance page, a vector
env stepped with two threads was about 3% slower than with one at 64
worlds, level at 128, and 4-5% faster at 256.
"""


THREADING_LAYER = "workqueue"
"""numba's threading layer for the threaded kernels, unless the user chose one (see the module docstring)."""


class _ThreadCount(threading.local):
    """The thread count of the innermost :func:`threads` block, per Python thread.

    A class default, since a missing attribute would cost an exception at every kernel call.
    """

    count = 1


_local = _ThreadCount()
# numba's workqueue threading layer (the one that is always there) aborts the process when two
# Python threads launch parallel code at once; one lock keeps the threaded kernels from doing so.
_parallel_lock = threading.Lock()


# GNU OpenMP (numba's omp layer on most Linux machines) aborts a forked child that starts
# threads once the parent's pool was running. A child forked after a threaded kernel ran runs
# them serially instead (the same results) and says so once.
class _PoolState:
    started = False  # this process has launched a threaded kernel
    layer_chosen = False  # _choose_threading_layer has run in this process
    forked_after_start = False  # this process was forked from one that had
    warned = False


_pool = _PoolState()


def _after_fork_in_child() -> None:
    _pool.forked_after_start = _pool.forked_after_start or _pool.started


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_after_fork_in_child)


def kernel_cache_dir() -> Path | None:
    """The folder for the compiled kernels' cache, created if needed; ``None`` if none is writable.

    In order: ``AUV_CAPTURE_CACHE_DIR``; numba's own ``NUMBA_CACHE_DIR``;
    ``auv_capture_env/numba`` in the user's cache folder (``XDG_CACHE_HOME``
    or ``~/.cache``; ``LOCALAPPDATA`` on Windows).
    """
    chosen = os.environ.get("AUV_CAPTURE_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
    if chosen:
        folder = Path(chosen)
    else:
        if sys.platform == "win32":
            base = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
        else:
            base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        folder = Path(base) / "auv_capture_env" / "numba"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (OSError, RuntimeError):  # RuntimeError: Path.home() without a home directory
        return None
    return folder if os.access(folder, os.W_OK | os.X_OK) else None


def _numba_available() -> bool:
    if os.environ.get("AUV_CAPTURE_JIT", "1").strip() == "0":
        return False
    try:
        found = importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):  # ValueError: a module entry without a spec
        found = False
    if not found:  # numba is a dependency; this guards exotic platforms
        warnings.warn(
            "numba could not be imported; auv_capture_env runs its numpy reference instead "
            "(the same results, slower). Set AUV_CAPTURE_JIT=0 to choose that without this warning.",
            stacklevel=3,
        )
    return found


ENABLED: bool = _numba_available()
"""Whether the compiled kernels are in use (numba present and ``AUV_CAPTURE_JIT != 0``)."""


def _compile(function: Callable[..., Any], parallel: bool = False) -> Callable[..., Any]:
    """``function`` compiled by numba (imported here, at the first compilation), cached in :func:`kernel_cache_dir`."""
    import numba
    from numba.core import config as numba_config

    if parallel and not _pool.layer_chosen:  # before numba can start its pool (compiling may)
        _choose_threading_layer()
    module = sys.modules[function.__module__]
    if getattr(module, "prange", None) is range:  # the loop's world loop: numba's prange (range when serial)
        setattr(module, "prange", numba.prange)  # noqa: B010
    if parallel:
        # A copy under another name: numba's disk cache is keyed by the function's name, and the
        # serial and the threaded compilation of one loop would overwrite each other's entry.
        function = types.FunctionType(
            function.__code__, function.__globals__, function.__name__, function.__defaults__, function.__closure__
        )
        function.__qualname__ += "__parallel"

    def compiled(cache: bool) -> Callable[..., Any]:
        return numba.njit(cache=cache, nogil=True, error_model="numpy", parallel=parallel)(function)

    cache_dir = kernel_cache_dir()
    if cache_dir is None:  # nowhere to write: compile in every process rather than beside the package
        return compiled(cache=False)
    # numba picks the folder when the function is decorated; point it at ours only for this
    # call, so that other numba code in the process keeps its own setting.
    saved = getattr(numba_config, "CACHE_DIR", "")
    setattr(numba_config, "CACHE_DIR", str(cache_dir))  # noqa: B010 - set at run time, unknown to the type stubs
    try:
        return compiled(cache=True)
    except RuntimeError:  # no cache locator accepted the folder: compile every run
        return compiled(cache=False)
    finally:
        setattr(numba_config, "CACHE_DIR", saved)  # noqa: B010


def _choose_threading_layer() -> None:
    """Ask numba for :data:`THREADING_LAYER` before its first threaded launch, unless the user chose a layer."""
    _pool.layer_chosen = True
    if os.environ.get("NUMBA_THREADING_LAYER"):
        return
    from numba.core import config as numba_config
    from numba.np.ufunc import parallel

    if getattr(parallel, "_is_initialized", True) or str(getattr(numba_config, "THREADING_LAYER", "")) != "default":
        return  # numba's pool runs already, or numba's layer was set in code: leave it
    setattr(numba_config, "THREADING_LAYER", THREADING_LAYER)  # noqa: B010 - unknown to the type stubs


def _fork_unsafe_layer() -> bool:
    """Whether this forked child's inherited threading layer is OpenMP (warns once when it is)."""
    import numba

    try:
        layer = numba.threading_layer()
    except ValueError:  # no layer started in the parent after all
        return False
    if layer != "omp":
        return False
    if not _pool.warned:
        _pool.warned = True
        warnings.warn(
            "this process was forked after numba's OpenMP threads had started; its threaded kernels run on "
            "one thread (the same results). Create worker processes before the first threaded step, or use "
            "the 'spawn' or 'forkserver' start method, to keep them threaded.",
            RuntimeWarning,
            stacklevel=4,
        )
    return True


def max_threads() -> int:
    """The most threads a :func:`threads` block may ask for (numba's ``NUMBA_NUM_THREADS``; 1 without kernels)."""
    if not ENABLED:
        return 1
    from numba.core import config as numba_config

    return int(getattr(numba_config, "NUMBA_NUM_THREADS"))  # noqa: B009 - unknown to the type stubs


def check_thread_count(count: int) -> None:
    """Raises :class:`ValueError` unless ``count`` is an int from 1 to :func:`max_threads`."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= max_threads():
        raise ValueError(
            f"threads must be an int from 1 to {max_threads()} (numba's NUMBA_NUM_THREADS"
            f"{'' if ENABLED else '; the kernels are off, so only 1'}), got {count!r}"
        )


@contextmanager
def threads(count: int) -> Iterator[None]:
    """Runs the parallel kernels called inside the block on ``count`` threads (1: serially, the default).

    Only this Python thread's calls are affected, and only on batches of at
    least :data:`MIN_PARALLEL_WORLDS` worlds. The results are the same for
    every ``count``.

    Raises:
        ValueError: ``count`` is not an int from 1 to :func:`max_threads`.
    """
    check_thread_count(count)
    previous = _local.count
    _local.count = int(count)
    try:
        yield
    finally:
        _local.count = previous


class Kernel:
    """A compiled loop and the numpy reference it equals bit for bit; call it like either.

    Args:
        loop: The kernel in plain loops (what numba compiles).
        reference: The numpy code it replaces: the same arguments, the same
            results (and the same writes into arguments it fills in place).
        example: ``example(rng)`` draws a tuple of valid arguments, for the
            bit-equality test.
        helpers: Plain functions the loop calls; they are compiled first and
            rebound in the loop's module so that the compiled loop calls them
            compiled.
        parallel: The loop's outer loop is ``for w in prange(b)`` over the
            worlds, each iteration writing only its world's rows; a second,
            threaded compilation then serves :func:`threads` blocks.
        batch_arg: Position of an argument whose first axis is the number
            of worlds (read to decide whether a batch is large enough to
            run threaded).
    """

    def __init__(
        self,
        loop: Callable[..., Any],
        reference: Callable[..., Any],
        example: Callable[[np.random.Generator], tuple[Any, ...]],
        helpers: tuple[Callable[..., Any], ...] = (),
        parallel: bool = False,
        batch_arg: int = 0,
    ) -> None:
        self.name = f"{loop.__module__}.{loop.__qualname__}"
        self.loop = loop
        self.reference = reference
        self.example = example
        self.helpers = helpers
        self.parallel = parallel
        self.batch_arg = batch_arg
        self._compiled: Callable[..., Any] | None = None
        self._compiled_parallel: Callable[..., Any] | None = None
        self.__doc__ = loop.__doc__

    def _compile_helpers(self) -> None:
        module = sys.modules[self.loop.__module__]
        for helper in self.helpers:
            if getattr(module, helper.__name__) is helper:
                setattr(module, helper.__name__, _compile(helper))

    @property
    def compiled(self) -> Callable[..., Any]:
        """The compiled loop (numba's dispatcher), compiled or loaded from the cache at the first access."""
        if self._compiled is None:
            self._compile_helpers()
            self._compiled = _compile(self.loop)
        return self._compiled

    @property
    def compiled_parallel(self) -> Callable[..., Any]:
        """The threaded compilation of a ``parallel`` kernel (numba's ``parallel=True``), made at the first access.

        Raises:
            TypeError: The kernel was not registered with ``parallel=True``.
        """
        if not self.parallel:
            raise TypeError(f"{self.name} is not a parallel kernel")
        if self._compiled_parallel is None:
            self._compile_helpers()
            self._compiled_parallel = _compile(self.loop, parallel=True)
        return self._compiled_parallel

    def __call__(self, *args: Any) -> Any:
        """The compiled loop's result when :data:`ENABLED`, else the reference's (the same).

        Inside a :func:`threads` block with more than one thread, a parallel
        kernel on at least :data:`MIN_PARALLEL_WORLDS` worlds runs its
        threaded compilation.
        """
        if not ENABLED:
            return self.reference(*args)
        if self.parallel:
            count = _local.count
            if count > 1 and args[self.batch_arg].shape[0] >= MIN_PARALLEL_WORLDS:
                return self._call_threaded(count, args)
        compiled = self._compiled  # the attribute, not the property: this runs several times per step
        return (compiled if compiled is not None else self.compiled)(*args)

    def _call_threaded(self, count: int, args: tuple[Any, ...]) -> Any:
        import numba

        if _pool.forked_after_start and _fork_unsafe_layer():
            compiled = self._compiled if self._compiled is not None else self.compiled
            return compiled(*args)
        compiled = self._compiled_parallel if self._compiled_parallel is not None else self.compiled_parallel
        with _parallel_lock:
            numba.set_num_threads(count)  # numba's count is per calling thread: set it for this launch
            _pool.started = True
            return compiled(*args)

    def __repr__(self) -> str:
        return f"Kernel({self.name})"


KERNELS: dict[str, Kernel] = {}
"""Every registered kernel by ``module.name``."""


def kernel(
    *,
    reference: Callable[..., Any],
    example: Callable[[np.random.Generator], tuple[Any, ...]],
    helpers: tuple[Callable[..., Any], ...] = (),
    parallel: bool = False,
    batch_arg: int = 0,
) -> Callable[[Callable[..., Any]], Kernel]:
    """Registers the decorated loop as a :class:`Kernel` of ``reference`` (see the module docstring)."""

    def register(loop: Callable[..., Any]) -> Kernel:
        made = Kernel(loop, reference, example, helpers, parallel, batch_arg)
        if made.name in KERNELS:
            raise ValueError(f"kernel {made.name} is registered twice")
        KERNELS[made.name] = made
        return made

    return register
