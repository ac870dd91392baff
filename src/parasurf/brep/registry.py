"""The construction registry: which builder makes the B-rep of which analytic surface class.

``construct`` is a ``functools.singledispatch`` on the analytic surface's class; each builder is
registered in its own module, next to its code (:mod:`.surfaces`, :mod:`.sweeps`,
:mod:`.revolve`). Builders of open patches and closed sweeps register with
:func:`construction`, which first applies the checks every such surface shares (it has area;
it closes when a solid is asked for) and passes the decision on. A class without a builder is
fitted (:func:`fitted`).
"""
from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..analytic.base import Surface
from ..tolerances import DEFAULT_TOLERANCES
from . import fit, make, sheet

__all__ = ["Built", "Request", "Target", "construct", "construction", "closes", "identity_param", "VOLUME_FIT",
           "CURVE_FIT", "RECORD_FLOOR"]

#: relative volume accuracy the fits of closed solids and walls aim at (well inside the 1e-7 the
#: thickened solids are held to against Steiner's formula; a 2-D fit reaches it through its
#: mean deviation, which costs a few nodes, not the many a bound everywhere would)
VOLUME_FIT = 5e-9

#: relative volume accuracy guaranteed by curve fits (a bound everywhere, volume / area = scale)
CURVE_FIT = 5e-8

#: a solid's recorded tolerance is at least this times the part size: the cross-check's area and
#: volume bound (measure_per_tolerance x tolerance / size) is then 1e-6 and its normal bound
#: 1e-4 rad, which the fits meet without the many more spans (and the much slower checks) the
#: 1e-6 rad floor of a tighter figure would take; the volume itself is fitted to VOLUME_FIT
#: through the sheets' mean deviation
RECORD_FLOOR = 1e-7


@dataclass(frozen=True)
class Target:
    """What a fit is held to.

    Attributes
    ----------
    distance : float
        The largest parametric deviation allowed (absolute); the tolerance ``recorded``, from
        which the cross-check's bounds follow.
    recorded : float
    angle : float
        The normal angle (radians) the cross-check allows for that record; the fits meet it.
    mean : float or None
        For a closed solid or a wall: the bound on the mean signed normal deviation of a sheet,
        what it moves the volume by per unit area (None when no volume depends on it); a surface
        fit measures it (:func:`parasurf.brep.fit.fit_grid`).
    tight : float
        The distance a curve fit is held to everywhere (the pole curves of a sweep, a loft's
        sections, offset profiles): cheap in one direction, and then a guaranteed bound on the
        volume's error (``CURVE_FIT`` relative) without measuring a mean.
    """

    distance: float
    recorded: float
    angle: float
    mean: float | None = None
    tight: float | None = None

    def __post_init__(self):
        if self.tight is None:
            object.__setattr__(self, "tight", self.distance)


@dataclass
class Built:
    """What a builder returns (before :func:`parasurf.brep.build` moves and checks it).

    ``self_intersecting`` says the input is known to self-intersect (built as requested), so
    the analyser's verdict "invalid" is expected; ``geom`` and ``vbreaks`` are the surface and
    face splits of a ruled loft, kept for capping it; ``patches`` the faces as
    :class:`~.sheet.Patch` (kernel parameters = analytic ones) when the builder knows them,
    which a thickening reuses as the sheet itself; ``fit_seconds`` the time spent fitting.
    """

    shape: Any
    exact: bool
    tolerance: float
    kind: str
    face_param: Callable | None = None
    notes: list = field(default_factory=list)
    self_intersecting: bool = False
    geom: Any = None
    vbreaks: Any = None
    patches: list | None = None
    fit_seconds: float = 0.0


@dataclass
class Request:
    """What :func:`parasurf.brep.build` asks of a builder.

    Attributes
    ----------
    solid : {"auto", True, False}
        As given to ``build`` (False when the shell is to be thickened).
    given_tolerance : float or None
        The caller's absolute fitting tolerance.
    notes : list of str
        Where builders record their decisions (shared with ``build``, in order).
    fixed_target : Target, optional
        Hold every fit to this (the sheet of a wall is fitted as its offsets are).
    """

    surface: Surface
    solid: Any
    given_tolerance: float | None
    notes: list
    fixed_target: Target | None = None

    @functools.cached_property
    def size(self) -> float:
        """The part size: the analytic layer's ``extent()`` (bounding-box diagonal), computed once."""
        return float(self.surface.extent())

    @property
    def tolerance(self) -> float:
        """Absolute fitting tolerance: the caller's, else the default times the part size."""
        if self.given_tolerance is not None:
            return self.given_tolerance
        return DEFAULT_TOLERANCES.approximation * self.size

    def target(self, scale: float | None = None) -> Target:
        """What a fit is held to: the tolerance, or for a solid with volume / boundary area = ``scale``
        (r / 2 for a round bar of radius r, t / 2 for a wall of thickness t) a distance tight enough
        for its volume -- a boundary within e moves the volume by at most area x e, so
        e = VOLUME_FIT x scale keeps it good to VOLUME_FIT relative -- recorded as at least
        ``RECORD_FLOOR`` times the part size, the distance the fits are held to everywhere (the
        mean deviation then keeps the volume). Never looser than the tolerance asked."""
        if self.fixed_target is not None:
            return self.fixed_target
        tol = self.tolerance
        if scale is None:
            return Target(tol, tol, self.angle_bound(tol))
        mean = min(tol, VOLUME_FIT * abs(scale))
        recorded = min(tol, max(mean, RECORD_FLOOR * self.size))
        return Target(recorded, recorded, self.angle_bound(recorded), mean, min(recorded, CURVE_FIT * abs(scale)))

    def record(self, target: Target, deviation: float, angle: float) -> float:
        """The tolerance a fit records: the target's when no volume depends on it (an open sheet);
        for a solid or a wall what was measured, with margin -- twice the largest deviation, and
        enough that the cross-check's normal bound (angle_per_tolerance x tolerance / size) is twice
        the largest normal angle measured -- and at least the mean's bound."""
        if target.mean is None:
            return target.recorded
        t = DEFAULT_TOLERANCES
        turn = 2.0 * angle * self.size / t.angle_per_tolerance if 2.0 * angle > t.angle else 0.0
        return max(target.mean, 2.0 * deviation, turn)

    def angle_bound(self, tolerance: float) -> float:
        """The normal-angle bound (radians) the cross-check holds a build fitted to ``tolerance`` to
        (:mod:`parasurf.check.bounds`); fits measure their normals against it."""
        t = DEFAULT_TOLERANCES
        return max(t.angle, t.angle_per_tolerance * tolerance / max(self.size, 1e-300))


def identity_param(u, v):
    """``face_param`` of a face whose (U, V) is the analytic (u, v)."""
    u, v = np.broadcast_arrays(np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64))
    return np.stack([u, v], axis=-1)


@functools.singledispatch
def closes(surface, size: float) -> tuple[bool, str]:
    """(closes into a solid, why not), decided on the analytic input before the kernel."""
    return False, f"a {type(surface).__name__} patch is an open surface"


def _check_area(surface, size: float) -> None:
    """Refuse a surface whose normal vanishes everywhere (it has no area), before the kernel."""
    (u0, u1), (v0, v1) = surface.domain
    nu, nv = surface.param_names
    if not size > 0:
        raise ValueError(f"surface: this {type(surface).__name__} collapses to a point (all samples coincide)")
    fr = (np.arange(17) + 0.5) / 17
    uu, vv = np.meshgrid(u0 + fr * (u1 - u0), v0 + fr * (v1 - v0), indexing="ij")
    n = np.linalg.norm(surface.normal(uu, vv, unit=False), axis=-1)
    if not np.nanmax(n) > 1e-12 * size * size:
        raise ValueError(f"surface: this {type(surface).__name__} is degenerate: Q_{nu} x Q_{nv} = 0 at every "
                         "sample, so it has no area (coincident sections or a sweep along its own profile?)")


def make_solid(surface, request: Request) -> bool:
    """The checks every non-revolution surface shares; whether to close it into a solid.

    Raises ValueError for a surface without area, or when ``solid=True`` and it does not close.
    """
    _check_area(surface, request.size)
    ok, why = closes(surface, request.size)
    if request.solid is True and not ok:
        raise ValueError(f"solid: a Solid was requested but {why}; use thickness= to thicken it instead")
    return ok and request.solid is not False


@functools.singledispatch
def construct(surface, request: Request) -> Built:
    """The B-rep of ``surface``; the fallback fits a bicubic B-spline to a surface without a builder."""
    make_solid(surface, request)
    target = request.target()
    tol = target.distance
    fitted = fit.fit_patch(surface, *surface.domain, tol=tol, angle_tol=target.angle)
    (u0, u1), (v0, v1) = surface.domain
    return Built(make.face_from_surface(fitted.geom, 1e-7), False, float(tol), "fitted", identity_param,
                 [f"no exact kernel form for {type(surface).__name__}: B-spline interpolation at "
                  f"{fitted.samples[0]} x {fitted.samples[1]} samples, deviation {fitted.deviation:.3g}, "
                  f"{fitted.seconds:.2f} s"],
                 patches=[sheet.Patch((u0, u1), (v0, v1), fitted.geom, exact=False, deviation=fitted.deviation)],
                 fit_seconds=fitted.seconds)


def construction(cls: type):
    """Register ``builder(surface, request, make_solid)`` for ``cls``: :func:`make_solid` first."""
    def register(builder):
        @construct.register(cls)
        @functools.wraps(builder)
        def checked_first(surface, request: Request) -> Built:
            return builder(surface, request, make_solid(surface, request))
        return builder
    return register
