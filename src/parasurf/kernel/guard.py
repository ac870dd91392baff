"""Checked access to the OpenCascade kernel: failures in the kernel's words, results verified.

Every kernel call goes through :func:`kernel`, which turns any OCP exception
(``Standard_Failure`` and its relatives, which do not share a Python base class) into
:class:`parasurf.errors.KernelError` with the kernel's own words; :func:`done` does the same
for an algorithm whose ``IsDone()`` is false. :func:`checked` then refuses to trust a result
until ``BRepCheck_Analyzer`` accepts it (one ``ShapeFix_Shape`` pass allowed), its bounding
box is finite and, for solids, its volume is positive.
"""
from __future__ import annotations

import contextlib
import math

import numpy as np
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps
from OCP.ShapeFix import ShapeFix_Shape
from OCP.TopAbs import TopAbs_SOLID

from ..errors import KernelError, ParasurfError
from . import topo

__all__ = ["kernel", "done", "checked", "analyzer_ok", "fix", "volume"]


@contextlib.contextmanager
def kernel(operation: str):
    """Run a block of kernel calls; any kernel exception becomes ``KernelError(operation, ...)``."""
    try:
        yield
    except (ParasurfError, ValueError) as exc:
        if isinstance(exc, ParasurfError):
            raise
        # build123d reports its own failures as ValueError; they are kernel-side failures here
        # because every user input has been validated before this block is entered.
        raise KernelError(operation, f"ValueError: {exc}") from exc
    except Exception as exc:  # OCP exceptions have no common Python base class
        msg = str(exc) or "(no message)"
        raise KernelError(operation, f"{type(exc).__name__}: {msg}") from exc


def done(builder, operation: str):
    """Raise ``KernelError`` unless ``builder.IsDone()``; return its shape otherwise."""
    if not builder.IsDone():
        err = ""
        if hasattr(builder, "Error"):
            with contextlib.suppress(Exception):
                err = f" (error status {builder.Error()})"
        raise KernelError(operation, f"IsDone() returned false{err}")
    shape = builder.Shape()
    if shape is None or shape.IsNull():
        raise KernelError(operation, "the kernel returned a null shape")
    return shape


def volume(shape, eps: float = 1e-10) -> float:
    """Volume by adaptive Gauss-Kronrod (``VolumePropertiesGK``); the default Gauss rule of
    ``VolumeProperties`` is only good to ~1e-4 relative on NURBS faces. Enough for the sign
    and the order of magnitude :func:`checked` needs; :mod:`parasurf.kernel.props` measures."""
    props = GProp_GProps()
    with kernel("BRepGProp.VolumePropertiesGK"):
        BRepGProp.VolumePropertiesGK_s(shape, props, float(eps))
    return float(props.Mass())


def analyzer_ok(shape) -> bool:
    """``BRepCheck_Analyzer``'s verdict on ``shape``."""
    with kernel("BRepCheck_Analyzer"):
        return bool(BRepCheck_Analyzer(shape).IsValid())


def fix(shape):
    """One ``ShapeFix_Shape`` pass over ``shape`` (a new shape; the input is not touched)."""
    with kernel("ShapeFix_Shape"):
        sf = ShapeFix_Shape(shape)
        sf.Perform()
        return sf.Shape()


def _analyzed(shape, operation: str, notes: list[str], allow_invalid: bool):
    """``shape`` when the analyser accepts it, else its ShapeFix repair when that is accepted."""
    if analyzer_ok(shape):
        return shape
    fixed = fix(shape)
    if not fixed.IsNull() and analyzer_ok(fixed):
        notes.append(f"{operation}: BRepCheck_Analyzer rejected the raw result; ShapeFix_Shape repaired it")
        return fixed
    if allow_invalid:
        notes.append(f"{operation}: BRepCheck_Analyzer reports the shape invalid (expected for this input)")
        return shape
    raise KernelError(operation, "BRepCheck_Analyzer reports the result invalid")


def checked(shape, operation: str, *, notes: list[str], allow_invalid: bool = False):
    """Verify a kernel result; return the (possibly re-oriented) shape.

    Checks, in order: not null; ``BRepCheck_Analyzer`` valid (one ``ShapeFix_Shape`` pass is
    tried first when it is not); finite bounding box; positive volume for solids (a
    negative volume is fixed by reversing the solid). ``allow_invalid`` (known
    self-intersecting inputs) turns an invalid analyser verdict into a note.
    """
    if shape is None or shape.IsNull():
        raise KernelError(operation, "the kernel returned a null shape")
    shape = _analyzed(shape, operation, notes, allow_invalid)
    box = topo.bbox(shape, optimal=False)
    if box is None:
        raise KernelError(operation, "the bounding box is void or open")
    if not np.all(np.isfinite(box)):
        raise KernelError(operation, f"non-finite bounding box {box.tolist()}")
    if shape.ShapeType() == TopAbs_SOLID:
        vol = volume(shape)
        if vol < 0:
            shape = shape.Reversed()
            notes.append(f"{operation}: solid was inside out (volume {vol:.6g}); reversed")
            vol = volume(shape)
        if not vol > 0 or not math.isfinite(vol):
            raise KernelError(operation, f"solid has non-positive volume {vol!r}")
    return shape
