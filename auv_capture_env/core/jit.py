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
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["ENABLED", "KERNELS", "Kernel", "kernel", "kernel_cache_dir"]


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


def _compile(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` compiled by numba (imported here, at the first compilation), cached in :func:`kernel_cache_dir`."""
    from numba import njit
    from numba.core import config as numba_config

    cache_dir = kernel_cache_dir()
    if cache_dir is None:  # nowhere to write: compile in every process rather than beside the package
        return njit(cache=False, nogil=True, error_model="numpy")(function)
    # numba picks the folder when the function is decorated; point it at ours only for this
    # call, so that other numba code in the process keeps its own setting.
    saved = getattr(numba_config, "CACHE_DIR", "")
    setattr(numba_config, "CACHE_DIR", str(cache_dir))  # noqa: B010 - set at run time, unknown to the type stubs
    try:
        return njit(cache=True, nogil=True, error_model="numpy")(function)
    except RuntimeError:  # no cache locator accepted the folder: compile every run
        return njit(cache=False, nogil=True, error_model="numpy")(function)
    finally:
        setattr(numba_config, "CACHE_DIR", saved)  # noqa: B010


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
    """

    def __init__(
        self,
        loop: Callable[..., Any],
        reference: Callable[..., Any],
        example: Callable[[np.random.Generator], tuple[Any, ...]],
        helpers: tuple[Callable[..., Any], ...] = (),
    ) -> None:
        self.name = f"{loop.__module__}.{loop.__qualname__}"
        self.loop = loop
        self.reference = reference
        self.example = example
        self.helpers = helpers
        self._compiled: Callable[..., Any] | None = None
        self.__doc__ = loop.__doc__

    @property
    def compiled(self) -> Callable[..., Any]:
        """The compiled loop (numba's dispatcher), compiled or loaded from the cache at the first access."""
        if self._compiled is None:
            module = sys.modules[self.loop.__module__]
            for helper in self.helpers:
                if getattr(module, helper.__name__) is helper:
                    setattr(module, helper.__name__, _compile(helper))
            self._compiled = _compile(self.loop)
        return self._compiled

    def __call__(self, *args: Any) -> Any:
        """The compiled loop's result when :data:`ENABLED`, else the reference's (the same)."""
        if not ENABLED:
            return self.reference(*args)
        compiled = self._compiled  # the attribute, not the property: this runs several times per step
        return (compiled if compiled is not None else self.compiled)(*args)

    def __repr__(self) -> str:
        return f"Kernel({self.name})"


KERNELS: dict[str, Kernel] = {}
"""Every registered kernel by ``module.name``."""


def kernel(
    *,
    reference: Callable[..., Any],
    example: Callable[[np.random.Generator], tuple[Any, ...]],
    helpers: tuple[Callable[..., Any], ...] = (),
) -> Callable[[Callable[..., Any]], Kernel]:
    """Registers the decorated loop as a :class:`Kernel` of ``reference`` (see the module docstring)."""

    def register(loop: Callable[..., Any]) -> Kernel:
        made = Kernel(loop, reference, example, helpers)
        if made.name in KERNELS:
            raise ValueError(f"kernel {made.name} is registered twice")
        KERNELS[made.name] = made
        return made

    return register
