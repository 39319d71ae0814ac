"""Worker processes that die with their parent.

A worker of ``auv-capture compare`` (and so of ``baselines/rl_table.py``)
calls :func:`die_with_parent` when it starts. On Linux the kernel sends it
``SIGTERM`` the moment its parent thread exits, however the parent ends
(``prctl(PR_SET_PDEATHSIG)`` through ctypes); elsewhere, or when that call
is not available, a daemon thread polls the parent's pid twice a second and
ends the worker when it changes (the worker was re-parented). Either way a
``SIGKILL`` of the parent leaves no orphan running on.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

__all__ = ["die_with_parent"]

_PR_SET_PDEATHSIG = 1
POLL_S = 0.5
"""Seconds between two looks at the parent's pid in the portable fallback."""


def _kernel_death_signal() -> bool:
    """Ask Linux to send SIGTERM to this process when its parent dies; whether it agreed."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(1)  # the parent is gone: nothing of this worker's is wanted any more
        time.sleep(POLL_S)


def die_with_parent(parent: int) -> str:
    """End this process when ``parent`` (its parent's pid, taken before the fork or spawn) ends.

    Returns:
        ``"prctl"`` or ``"poll"``: how (for tests and logs).
    """
    how = "prctl" if _kernel_death_signal() else "poll"
    if how == "poll":
        threading.Thread(target=_watch, args=(parent,), name="die-with-parent", daemon=True).start()
    if os.getppid() != parent:  # the parent died before the signal was asked for
        os._exit(1)
    return how
