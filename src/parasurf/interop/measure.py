"""Accurate area, volume and centroid of any shape, beside the figure the kernel gives by default.

build123d's ``Shape.volume`` and CadQuery's ``Shape.Volume()`` (and ``.area`` / ``Area()``) both
call ``BRepGProp.VolumeProperties_s(shape, props)`` (``SurfaceProperties_s``) with no tolerance:
OCCT then integrates every face as one patch at a fixed order. On a B-spline revolution that is
far off -- the mug of Fig. 6-10 (exact 6.41435268753667) comes out 5.3959, 16 % low -- so a user
checking a correct parasurf STEP file with those calls sees a wrong part. :func:`measure` gives
the accurate figures of :func:`parasurf.kernel.props.props` (composite Gauss-Legendre on the
face geometry where a face is its whole UV rectangle, GProp over knot spans and small pieces
elsewhere, volumes by the divergence theorem), each with its error estimate, and the default
figures beside them, saying when those are off by more than :data:`DEFAULT_OFF`.
"""
from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from typing import Any

from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps

from ..kernel import props as kernel_props
from ..kernel import topo
from .shapes import topods

__all__ = ["Measures", "measure", "default_figures", "DEFAULT_OFF"]

#: the kernel default is reported as off when it misses the accurate figure by more than this (relative)
DEFAULT_OFF = 1e-6


@dataclass(frozen=True)
class Measures:
    """Area, volume and centroid of a shape, with error estimates and the kernel's default figures.

    Attributes
    ----------
    area : float
        Total area of the faces (model units squared).
    volume : float or None
        Total volume of the solids; None for a shape without solids.
    centroid : (float, float, float)
        Volume centroid (area centroid without solids).
    area_error : float
        Estimated relative error of ``area`` (the stopping bounds of the rules used).
    volume_error : float or None
        Estimated relative error of ``volume``.
    default_area, default_volume : float, float or None
        ``BRepGProp`` with its default arguments: what build123d ``.area`` / ``.volume`` and
        CadQuery ``Area()`` / ``Volume()`` return.
    default_area_off, default_volume_off : float, float or None
        |default - accurate| / accurate.
    default_off : bool
        True when either default figure is off by more than :data:`DEFAULT_OFF`.
    """

    area: float
    volume: float | None
    centroid: tuple[float, float, float]
    area_error: float
    volume_error: float | None
    default_area: float
    default_volume: float | None
    default_area_off: float
    default_volume_off: float | None
    default_off: bool

    def to_dict(self) -> dict:
        """Plain JSON-ready numbers (the centroid as a list)."""
        out = asdict(self)
        out["centroid"] = list(self.centroid)
        return out


def default_figures(shape: Any) -> tuple[float, float | None]:
    """(area, volume or None) by ``BRepGProp`` with default arguments, as build123d and CadQuery call it."""
    shape = topods(shape)
    surface = GProp_GProps()
    BRepGProp.SurfaceProperties_s(shape, surface)
    if not topo.count(shape, "solid"):
        return float(surface.Mass()), None
    volume = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, volume)
    return float(surface.Mass()), float(volume.Mass())


def _relative_to(value: float, reference: float) -> float:
    return abs(value - reference) / abs(reference) if reference != 0 else abs(value)


def _relative(value: float | None, reference: float | None) -> float | None:
    if value is None or reference is None:
        return None
    return _relative_to(value, reference)


def _volume_error(accurate: kernel_props.Props) -> float | None:
    """Relative error bound of the accurate volume (None without solids: volume and error are None together)."""
    if accurate.volume is None or accurate.volume_error is None:
        return None
    return _relative_to(accurate.volume + accurate.volume_error, accurate.volume)


def _step_shape(path: Any, accurate: kernel_props.Props | None) -> tuple[Any, kernel_props.Props | None]:
    """The free shapes of a STEP file as one shape, and its accurate figures when the reader has them."""
    from .foreign import step_entries

    entries = step_entries(path)
    if not entries:
        raise ValueError(f"shape: the STEP file {str(path)!r} holds no shape")
    if len(entries) == 1:
        return entries[0].shape, entries[0].props if accurate is None else accurate
    return topo.compound([entry.shape for entry in entries]), accurate


def measure(shape: Any, *, accurate: kernel_props.Props | None = None) -> Measures:
    """Accurate area, volume and centroid of ``shape``, with error estimates and the kernel default beside them.

    Parameters
    ----------
    shape : build123d Shape, cadquery Shape or Workplane, TopoDS_Shape, BrepBuild, or a STEP path
        A STEP file (str or path-like, ``.step`` / ``.stp``) is read as untrusted input (in a
        child process, references checked); its free shapes are measured together.
    accurate : Props, optional
        ``parasurf.kernel.props.props(shape)`` when it is at hand already (a STEP reader's
        figures): not computed again.

    Returns
    -------
    Measures

    Examples
    --------
    >>> import parasurf as ps
    >>> from parasurf.interop import measure
    >>> m = measure(ps.to_brep(ps.Sphere(1.0)))
    >>> abs(m.volume - 4.18879020478639) < 1e-9, m.volume_error < 1e-9
    (True, True)
    """
    if isinstance(shape, (str, os.PathLike)):
        shape, accurate = _step_shape(shape, accurate)
    shape = topods(shape)
    if accurate is None:
        accurate = kernel_props.props(shape)
    area, volume = default_figures(shape)
    area_off = _relative_to(area, accurate.area)
    volume_off = _relative(volume, accurate.volume)
    off = bool(area_off > DEFAULT_OFF or (volume_off is not None and volume_off > DEFAULT_OFF))
    cx, cy, cz = accurate.centroid
    return Measures(
        area=float(accurate.area), volume=None if accurate.volume is None else float(accurate.volume),
        centroid=(float(cx), float(cy), float(cz)),
        area_error=float(_relative_to(accurate.area + accurate.area_error, accurate.area)),
        volume_error=_volume_error(accurate),
        default_area=area, default_volume=volume, default_area_off=float(area_off), default_volume_off=volume_off,
        default_off=off)
