"""BLAS on one thread around parasurf's array work, whatever thread count the caller's process has.

The grid paths are small matrix products (a 300 x 10 basis by a 10 x 900 net): OpenBLAS's
threads, on by default, cost more than they give there, and on a busy machine far more (measured
on 2 shared cores: a 300 x 300 grid 0.29 ms on one thread, 0.51 ms on the default two; the grid
derivatives 1.1 ms against 2.2 ms). Users do not set ``OPENBLAS_NUM_THREADS``, so parasurf sets
the count itself, for the duration of its own call only: :func:`one_thread` (a context manager)
and :func:`pinned` (a decorator) set every BLAS library threadpoolctl finds to one thread on entry
and restore the caller's counts on exit. Nested calls pay nothing more (a per-thread depth), a
process already on one thread pays two reads, and the rest ~5 µs a call. The count is a process
setting: a thread of the caller's running BLAS at the same moment also runs on one thread.
"""
from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

from . import _malloc

__all__ = ["one_thread", "pinned", "blas_libraries"]

F = TypeVar("F", bound=Callable[..., Any])

_state = threading.local()
_libraries: list | None = None
_lock = threading.Lock()


def blas_libraries() -> list:
    """threadpoolctl's controllers of the BLAS libraries loaded (found once; [] without threadpoolctl)."""
    global _libraries
    if _libraries is None:
        with _lock:
            if _libraries is None:
                try:
                    import numpy  # noqa: F401 - its BLAS must be loaded to be found
                    import threadpoolctl

                    _libraries = [c for c in threadpoolctl.ThreadpoolController().lib_controllers
                                  if c.user_api == "blas"]
                except Exception:  # noqa: BLE001 - no threadpoolctl, or a library it cannot drive
                    _libraries = []
    return _libraries


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """Every BLAS library on one thread inside the block, the caller's counts restored after it."""
    depth = getattr(_state, "depth", 0)
    _state.depth = depth + 1
    if depth:
        try:
            yield
        finally:
            _state.depth = depth
        return
    _malloc.settle()      # the allocator too: the hot paths' speed must not depend on the caller's history
    changed = []
    try:
        for library in blas_libraries():
            count = library.get_num_threads()
            if count != 1:
                library.set_num_threads(1)
                changed.append((library, count))
        yield
    finally:
        for library, count in changed:
            library.set_num_threads(count)
        _state.depth = depth


def pinned(fn: F) -> F:
    """``fn`` run inside :func:`one_thread`."""
    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with one_thread():
            return fn(*args, **kwargs)
    return wrapper  # type: ignore[return-value]
