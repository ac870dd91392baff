"""Figures of one shape computed once and shared, for as long as a :func:`shared` block lasts.

Why it exists: one part's pipeline measures the same B-rep many times: the cross-check reads its
faces and integrates their areas and volumes, the measures stage integrates the whole shape
again, and the STEP, STL and glTF exports each measure it before they write. On a fitted sweep
the face quadrature (``evaluate.face_integrals``) was three quarters of those stages' time. Inside
``with memo.shared():`` (``app.pipeline.process_part`` opens one per part) a figure of a shape is
computed once and handed out again for the same shape; outside such a block nothing is kept, so
a library caller's memory is never held.

Identity is OpenCascade's: the same ``TShape`` under the same ``Location`` (``IsSame``), with the
same ``Orientation`` too where the figure depends on it (``IsEqual``). The table holds the shapes
it has seen, so an address can not be reused by another shape while the block lasts. A shape
written to a file and read back is a different shape and is measured again: that is the
verification of the file, never skipped.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable, Iterator
from contextlib import contextmanager
from typing import Any, TypeVar

__all__ = ["shared", "remembered", "remember", "recalled", "of_object", "active"]

T = TypeVar("T")

class _Table(dict):
    """One block's entries, (kind, extra key, hash) -> [(shape, value), ...], and what closes at its end."""

    def __init__(self) -> None:
        super().__init__()
        self.closing: list[Callable[[], None]] = []


#: the open blocks' tables, innermost last
_TABLES: list[_Table] = []


@contextmanager
def shared() -> Iterator[None]:
    """Share the figures computed inside the block between every caller (see the module).

    At the block's end the ``closing`` callables of :func:`remember` run (a forked check that
    was never collected is stopped), then the table is dropped.
    """
    table = _Table()
    _TABLES.append(table)
    try:
        yield
    finally:
        _TABLES.remove(table)
        for close in reversed(table.closing):
            close()
        table.clear()


def _same_shape(oriented: bool) -> Callable[[Any, Any], bool]:
    """OpenCascade's identity: ``IsEqual`` (orientation too) or ``IsSame``."""
    return (lambda a, b: a.IsEqual(b)) if oriented else (lambda a, b: a.IsSame(b))


def _find(table: _Table, kind: str, obj: Any, key: Hashable, hashed: int,
          same: Callable[[Any, Any], bool]) -> tuple[list, Any, bool]:
    bucket = table.setdefault((kind, key, hashed), [])
    for seen, value in bucket:
        if same(seen, obj):
            return bucket, value, True
    return bucket, None, False


def _computed(kind: str, obj: Any, compute: Callable[[], T], key: Hashable, hashed: int,
              same: Callable[[Any, Any], bool]) -> T:
    """``compute()`` once per object (by ``same``) in the open block; every time without one."""
    if not _TABLES:
        return compute()
    bucket, value, found = _find(_TABLES[-1], kind, obj, key, hashed, same)
    if found:
        return value
    value = compute()
    bucket.append((obj, value))
    return value


def remember(kind: str, shape: Any, value: Any, *, key: Hashable = (), oriented: bool = True,
             closing: Callable[[], None] | None = None) -> None:
    """Keep ``value`` for ``shape`` until the open block ends (nothing is kept without one).

    ``closing`` runs at the block's end: the value's resources (a child process) are released.
    Without a block the caller keeps the value and its resources.
    """
    if not _TABLES:
        return
    table = _TABLES[-1]
    bucket, _, _ = _find(table, kind, shape, key, hash(shape), _same_shape(oriented))
    bucket.append((shape, value))
    if closing is not None:
        table.closing.append(closing)


def recalled(kind: str, shape: Any, *, key: Hashable = (), oriented: bool = True) -> Any:
    """The value kept for ``shape`` in the open block, or None."""
    if not _TABLES:
        return None
    return _find(_TABLES[-1], kind, shape, key, hash(shape), _same_shape(oriented))[1]


def active() -> bool:
    """Whether a :func:`shared` block is open."""
    return bool(_TABLES)


def remembered(kind: str, shape: Any, compute: Callable[[], T], *, key: Hashable = (),
               oriented: bool = True) -> T:
    """``compute()``, or the value it gave for the same ``shape`` (and ``key``) earlier in the block.

    Parameters
    ----------
    kind : str
        What is remembered ("face_geometry", "props", ...): one table entry per kind.
    shape : TopoDS_Shape
    compute : callable
        Makes the value; called once per shape while a block is open, every time otherwise.
    key : hashable
        Further arguments the value depends on (a tolerance).
    oriented : bool
        The value depends on the orientation (``IsEqual``), else only on the shape (``IsSame``).
    """
    return _computed(kind, shape, compute, key, hash(shape), _same_shape(oriented))


def of_object(kind: str, obj: Any, compute: Callable[[], T], *, key: Hashable = ()) -> T:
    """``compute()``, or the value it gave for the very object ``obj`` (and ``key``) earlier in the block.

    For values of objects that are not shapes (an analytic surface's area): identity is the
    object's own (``is``); the table holds the object, so its ``id`` is not reused meanwhile.
    """
    return _computed(kind, obj, compute, key, id(obj), lambda a, b: a is b)
