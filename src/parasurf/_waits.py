"""Blocking waits taken in slices, so that a signal another thread took is handled in time.

A signal sent to the process (SIGTERM, or SIGINT from ``kill``) goes to any one of its threads
that does not block it, and numpy's OpenBLAS threads block nothing. Python runs the handler in
the main thread between two bytecodes; a main thread asleep in ``waitpid`` or ``poll`` is not
woken by a signal the kernel gave to another thread, and handles it only when the call returns.
Measured: a SIGTERM to a process reading a STEP file in a child waited out the read's whole
60 s time limit before it ended the process. :func:`sliced` makes such a wait a series of waits
of at most :data:`SLICE` seconds, so a signal is handled within one slice.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

__all__ = ["SLICE", "sliced"]

#: the longest single blocking wait (seconds): how late a signal taken by another thread is handled
SLICE = 0.1

T = TypeVar("T")


def sliced(wait: Callable[[float | None], T], timeout: float | None) -> T:
    """``wait(t)`` with ``t`` at most :data:`SLICE` until it returns something true or ``timeout``
    seconds have passed (None: no limit); its last result."""
    deadline = None if timeout is None else time.monotonic() + max(0.0, timeout)
    while True:
        left = SLICE if deadline is None else min(SLICE, max(0.0, deadline - time.monotonic()))
        result = wait(left)
        if result or (deadline is not None and time.monotonic() >= deadline):
            return result
