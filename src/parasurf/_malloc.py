"""glibc's malloc set, once per process, to the thresholds it adapts to by itself after large frees.

parasurf's hot paths (a 256 x 256 cross-check) make and drop dozens of numpy temporaries of
0.5-3 MB. With glibc's start-up thresholds each of them is a fresh ``mmap`` (above 128 KB), or
heap that a later ``free`` trims away again, so every one of their pages is faulted in anew:
7,000-11,000 page faults (28-43 MB) and about 20 ms of a 110 ms check (measured: the mug
1.73 -> 1.42 µs per sample, 0 faults, with the thresholds below; benchmarks/bench_check.py).

glibc raises the thresholds itself: freeing an ``mmap``-ed block of S bytes (up to 32 MB)
sets the mmap threshold to S and the trim threshold to 2 S. How fast a check runs then depends
on which arrays the process happened to free before. :func:`settle` sets them, once, to where
that adaptation ends (32 MB and 64 MB), so it no longer depends on the caller's history: blocks
up to 32 MB come from the heap, and the heap keeps up to 64 MB of freed memory at its top for
reuse instead of giving it back and faulting it in again.

It does nothing where the C library is not glibc, and nothing when the process was started
with ``MALLOC_MMAP_THRESHOLD_`` or ``MALLOC_TRIM_THRESHOLD_`` set (the user's own choice), or
with ``PARASURF_MALLOC=system``.
"""
from __future__ import annotations

import ctypes
import os
import platform
import threading

__all__ = ["settle", "MMAP_THRESHOLD", "TRIM_THRESHOLD"]

#: glibc's largest dynamic mmap threshold (``DEFAULT_MMAP_THRESHOLD_MAX`` on 64-bit systems)
MMAP_THRESHOLD = 32 * 1024 * 1024
#: the trim threshold glibc pairs with it (twice the mmap threshold)
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD

#: mallopt parameter numbers (glibc's malloc.h)
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3

_settled: bool | None = None       # None: not tried yet
_lock = threading.Lock()


def _wanted() -> bool:
    if os.environ.get("PARASURF_MALLOC", "").strip().lower() == "system":
        return False
    if "MALLOC_MMAP_THRESHOLD_" in os.environ or "MALLOC_TRIM_THRESHOLD_" in os.environ:
        return False
    return platform.system() == "Linux" and platform.libc_ver()[0] == "glibc"


def _set() -> bool:
    if not _wanted():
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))


def settle() -> bool:
    """Set glibc's mmap and trim thresholds (see the module), the first time only; whether they are set."""
    global _settled
    if _settled is None:
        with _lock:
            if _settled is None:
                _settled = _set()
    return _settled
