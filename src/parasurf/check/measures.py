"""Area and volume of the analytic reference against the B-rep's.

The reference (:mod:`.reference`) says which faces are compared: all the faces and solids
against the solid's formulas or the surface made as a sheet, or, for a bare shape, the faces
that *carry* the surface: the faces nearest to at least one interior sample (not on the
boundary of the parameter domain), so that cap faces a solid adds to an open surface are left
out. The B-rep figures come from the one accurate integrator, :mod:`parasurf.kernel.props`
(GProp's plain figures, good only to 1e-8 .. 1e-5 on B-spline revolutions and NURBS faces, are
not computed here; the solids' quick ``VolumePropertiesGK`` figure of the validity check is
reported beside theirs).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kernel import props
from .project import Feet
from .reference import Reference, Scope
from .sample import Samples
from .validity import Validity

__all__ = ["Areas", "Volumes", "areas", "volumes", "relative_error"]


@dataclass(frozen=True)
class Areas:
    """The analytic area beside the area of the B-rep faces compared with it.

    Attributes
    ----------
    analytic, brep : float
    error : float or None
        |brep - analytic| / analytic; None when the analytic area is not positive.
    carrying : list of int
        The faces that carry the surface (nearest to an interior sample).
    measured : list of int
        The faces whose area ``brep`` is: all of them, or the carrying ones (``Reference.scope``).
    methods : list of str
        How their areas were obtained (:class:`parasurf.kernel.props.FaceArea`).
    """

    analytic: float
    brep: float
    error: float | None
    carrying: list = field(default_factory=list)
    methods: list = field(default_factory=list)
    measured: list = field(default_factory=list)


@dataclass(frozen=True)
class Volumes:
    """The analytic volume (None when the surface does not close) beside the B-rep solids' (None without).

    ``methods`` says how the solid volumes were obtained; ``gprop`` is GProp's quick figure
    (``VolumePropertiesGK``, None without solids).
    """

    analytic: float | None
    brep: float | None
    error: float | None
    methods: list = field(default_factory=list)
    gprop: float | None = None


def relative_error(value: float | None, reference: float | None) -> float | None:
    """|value - reference| / reference, or None when either is missing or the reference is not positive."""
    if value is None or reference is None or not reference > 0:
        return None
    return abs(value - reference) / reference


def carrying_faces(samples: Samples, feet: Feet) -> list[int]:
    """Faces nearest to an interior sample (all faces with a foot when no interior sample has one)."""
    found = feet.face >= 0
    carrying = sorted(int(k) for k in np.unique(feet.face[samples.interior & found]))
    return carrying or sorted(int(k) for k in np.unique(feet.face[found]))


def areas(reference: Reference, samples: Samples, feet: Feet) -> Areas:
    """The reference area against the faces it covers (:func:`parasurf.kernel.props.face_area`)."""
    carrying = carrying_faces(samples, feet)
    measured = carrying if reference.scope is Scope.CARRYING else list(range(len(feet.faces)))
    brep = 0.0
    methods = set()
    for k in measured:
        face = props.face_area(feet.faces[k])
        brep += face.area
        methods.add(face.method)
    return Areas(reference.area, brep, relative_error(brep, reference.area), carrying, sorted(methods), measured)


def volumes(reference: Reference, validity: Validity, feet: Feet) -> Volumes:
    """The reference volume against the solids' (:func:`parasurf.kernel.props.solid_volume`)."""
    analytic = reference.volume
    if not validity.solids:
        return Volumes(analytic, None, None)
    brep = 0.0
    methods = set()
    for solid, quick in zip(validity.solids, validity.solid_volumes):
        volume = props.solid_volume(solid, feet.faces, reference=quick)
        brep += volume.volume
        methods.add(volume.method)
    return Volumes(analytic, brep, relative_error(brep, analytic), sorted(methods),
                   float(sum(validity.solid_volumes)))
