"""What the cross-check is handed: a B-rep, and what its build says about it."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from ..brep.build import BrepBuild, build
from ..kernel import topo

__all__ = ["Subject", "subject", "build_options"]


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


def build_options(made) -> dict:
    """``brep.build``'s keyword arguments for what was ``made`` (:class:`~parasurf.check.reference.Made`).

    ``side`` is passed only when it is not the default, so a ``build`` that has no ``side`` yet
    still takes the rest.
    """
    options = {"solid": made.solid}
    if made.thickness is not None:
        options["thickness"] = made.thickness
    if made.side != "outside":
        options["side"] = made.side
    return options


def subject(surface, shape, made=None) -> Subject:
    """The :class:`Subject` of ``shape`` (a BrepBuild, a build123d or OCP shape; built when None,
    as ``made`` says: :class:`~parasurf.check.reference.Made`, default the plain build).

    Raises
    ------
    ValueError
        ``shape`` is none of these (the message names ``shape`` and the type given).
    """
    if shape is None:
        shape = build(surface) if made is None else build(surface, **build_options(made))
    if isinstance(shape, BrepBuild):
        return Subject(topo.to_topods(shape.shape), bool(shape.exact),
                       float(shape.tolerance) if shape.tolerance else None,
                       shape.face_param, str(shape.kind), list(shape.notes or []), bool(shape.self_intersecting))
    return Subject(topo.to_topods(shape))
