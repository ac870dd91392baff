"""What the cross-check is handed: a B-rep, and what its build says about it."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from ..brep.build import BrepBuild, build
from ..kernel import topo

__all__ = ["Subject", "subject"]


@dataclass(frozen=True)
class Subject:
    """The B-rep under check.

    Attributes
    ----------
    shape : TopoDS_Shape
    exact : bool
        The build says its geometry is the analytic surface itself (a bare shape is taken as exact).
    recorded_tolerance : float or None
        The fitting tolerance an approximated build recorded (absolute), None when none.
    face_param : callable or None
        ``face_param(u, v) -> (..., 2)``, the B-rep face's parameters of analytic (u, v), when the
        build knows them (projection seeds).
    kind : str
    notes : list of str
        The build's notes; the check appends its own.
    self_intersecting : bool
        The build says its input self-intersects (``BrepBuild.self_intersecting``).
    """

    shape: Any
    exact: bool = True
    recorded_tolerance: float | None = None
    face_param: Callable | None = None
    kind: str = ""
    notes: list = field(default_factory=list)
    self_intersecting: bool = False


def subject(surface, shape) -> Subject:
    """The :class:`Subject` of ``shape`` (a BrepBuild, a build123d or OCP shape; built when None).

    Raises
    ------
    ValueError
        ``shape`` is none of these (the message names ``shape`` and the type given).
    """
    if shape is None:
        shape = build(surface)
    if isinstance(shape, BrepBuild):
        return Subject(topo.to_topods(shape.shape), bool(shape.exact),
                       float(shape.tolerance) if shape.tolerance else None,
                       shape.face_param, str(shape.kind), list(shape.notes or []), bool(shape.self_intersecting))
    return Subject(topo.to_topods(shape))
