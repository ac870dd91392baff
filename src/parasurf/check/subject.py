"""What the cross-check is handed: a B-rep, and what its build says about it."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..brep.build import BrepBuild, build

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
    foreign : bool
        The B-rep is not a parasurf build but one the caller brings (a shape or a STEP file):
        its faces may be trimmed (:func:`parasurf.check.coverage.trim`).
    min_coverage : float or None
        The coverage the B-rep asks to be held to (``ForeignShape.min_coverage``).
    """

    shape: Any
    exact: bool = True
    recorded_tolerance: float | None = None
    face_param: Callable | None = None
    kind: str = ""
    notes: list = field(default_factory=list)
    self_intersecting: bool = False
    foreign: bool = False
    min_coverage: float | None = None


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


def _foreign(shape) -> Subject:
    """A shape the caller brings: build123d, CadQuery (Shape, Workplane), OCP, or a STEP file path."""
    from ..interop.foreign import foreign_shape  # interop sits above check (it checks operations): on use

    given = foreign_shape(shape)
    notes = [] if given.path is None else list(given.notes)
    return Subject(given.shape, kind=given.kind if given.path is not None else "", notes=notes, foreign=True,
                   min_coverage=given.min_coverage)


def subject(surface, shape, made=None) -> Subject:
    """The :class:`Subject` of ``shape`` (a BrepBuild; a build123d, CadQuery or OCP shape, a CadQuery
    Workplane or a STEP file path, see :func:`parasurf.interop.foreign.foreign_shape`; built when None,
    as ``made`` says: :class:`~parasurf.check.reference.Made`, default the plain build).

    Raises
    ------
    ValueError
        ``shape`` is none of these (the message names ``shape`` and the type given).
    """
    if shape is None:
        shape = build(surface) if made is None else build(surface, **build_options(made))
    if isinstance(shape, BrepBuild):
        return Subject(shape.topods, bool(shape.exact),
                       float(shape.tolerance) if shape.tolerance else None,
                       shape.face_param, str(shape.kind), list(shape.notes or []), bool(shape.self_intersecting))
    return _foreign(shape)
