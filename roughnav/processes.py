"""Child processes that end with their parent: the one helper the trainers' pools and the
sweep's pool share. Light on purpose (the standard library only), so that the sweep process,
which never imports torch, can use it."""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1
"""prctl option: the signal Linux sends this process when its parent dies."""


def die_with_parent(parent: int | None = None) -> None:
    """Ask Linux to SIGTERM this process when its parent dies (a killed notebook or sweep must
    not leave orphaned workers holding the CPUs, nor idle ones under PID 1); a no-op elsewhere.

    With ``parent`` (the pid the parent had when it started this process) it also ends at once
    if that parent has died already, the one case the signal cannot cover.
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if parent is not None and os.getppid() != parent:
        os._exit(1)
