"""Area, enclosed volume and closedness of analytic surfaces (numpy only).

Area A = ∬ |Q_u x Q_v| du dv (the surface element of Eq. 6-13's normal); volume of a closed
surface by the divergence theorem V = 1/3 ∬ (Q - c) · (Q_u x Q_v) du dv, and for a closed
:class:`~parasurf.analytic.surfaces.revolution.Revolution` by the disc integral
V = pi |∫ rho^2 z' dt| (Pappus). Open surfaces have no volume (None). The quadrature is the
budgeted panel refinement of :mod:`parasurf.analytic.quadrature`, panels aligned with
``Surface.breakpoints()``, until doubling changes the estimate by at most ``CONVERGED`` of the
integral of |f|; when the budget runs out a ``RuntimeWarning`` says so and the finest estimate
is returned. The closedness rules and the derivations are in ``docs/analytic.md`` ("Measures").
"""
from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _vec as v3
from . import _validate as V
from ._types import FloatArray
from .base import Derivatives, Surface, TransformedSurface
from .quadrature import (
    Budget,
    Piece,
    fit_start,
    graded_breaks,
    interior_breaks,
    piece_rules,
    refine,
    refine_spans,
    rule,
)
from .surfaces.revolution import Revolution

__all__ = ["area", "volume", "is_closed"]

#: relative agreement of successive refinements that ends the automatic refinement
CONVERGED = 1e-14
#: cap on quadrature nodes per parameter direction (automatic refinement)
MAX_NODES = 8192
#: cap on quadrature grid points of one estimate (evaluated in blocks of _CHUNK points)
MAX_POINTS = 1 << 22
#: cap on grid points summed over a whole refinement
MAX_EVALUATIONS = 1 << 24
#: the budget of the surface quadratures, and of the 1-D profile quadratures of revolutions
BUDGET = Budget(MAX_NODES, MAX_POINTS, MAX_EVALUATIONS)
PROFILE_BUDGET = Budget(64 * MAX_NODES, 64 * MAX_NODES, 4 * 64 * MAX_NODES)
_CHUNK = 1 << 17
_CLOSED_SAMPLES = 65
_CLOSED_TOL = 1e-9

Integrand = Callable[[FloatArray, Derivatives], FloatArray]
Estimate = tuple[float, float]


def _panels_arg(n: Any) -> tuple[int, int] | None:
    if n is None:
        return None
    if isinstance(n, tuple | list | np.ndarray):
        if len(n) != 2:
            raise ValueError(f"n: expected an int or a pair (n_u, n_v) of panels per span, got {n!r}")
        return V.integer("n[0]", n[0], minimum=1), V.integer("n[1]", n[1], minimum=1)
    k = V.integer("n", n, minimum=1)
    return k, k


def _start(breaks: FloatArray | list[float]) -> int:
    """Starting panels per span: one where there are many spans (knots, grading), else enough for 4."""
    return 1 if len(breaks) >= 3 else max(2, -(-4 // (len(breaks) + 1)))


def _warn_unconverged(what: str, error: float, exhausted: str) -> None:
    warnings.warn(f"measure: {what} did not converge to {CONVERGED:g} within its budget ({exhausted} reached, "
                  f"last change {error:.3g}); returning the finest estimate", RuntimeWarning, stacklevel=4)


def _surface_panels(surface: Surface) -> tuple[list[float], list[float]]:
    """Panel edges: the surface's breakpoints plus the grading towards isolated zeros of |n|."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = surface.breakpoints()
    def normal_length(us: FloatArray, vs: FloatArray) -> FloatArray:
        d = surface.grid_derivatives(us, vs)
        return v3.norm(v3.cross(d.Qu, d.Qv))

    gu, gv = graded_breaks(normal_length, (u0, u1), (v0, v1))
    return ([float(x) for x in interior_breaks(np.concatenate([bu, gu]), u0, u1)],
            [float(x) for x in interior_breaks(np.concatenate([bv, gv]), v0, v1)])


def _integrate(surface: Surface, integrand: Integrand, n: Any) -> float:
    """∬ integrand(Q, Derivatives) du dv with aligned composite Gauss-Legendre panels."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = _surface_panels(surface)
    fixed = _panels_arg(n)
    start = (_start(bu), _start(bv))
    if fixed is None:
        bu, bv = fit_start([bu, bv], start, BUDGET)

    def estimate(pu: int, pv: int) -> Estimate:
        us, wu = rule(u0, u1, bu, pu)
        vs, wv = rule(v0, v1, bv, pv)
        total = scale = 0.0
        step = max(1, _CHUNK // vs.size)        # rows per block: memory stays bounded
        for i in range(0, us.size, step):
            q = surface.grid(us[i:i + step], vs)
            d = surface.grid_derivatives(us[i:i + step], vs)
            f = integrand(q, d)
            total += float(wu[i:i + step] @ f @ wv)
            scale += float(wu[i:i + step] @ np.abs(f) @ wv)
        return total, scale

    if fixed is not None:
        return estimate(*fixed)[0]

    def pair_sums(u_pieces: list[Piece], v_pieces: list[Piece]) -> FloatArray:
        return _pair_sums(surface, integrand, u_pieces, v_pieces)

    # span by span; relative to the integral of |f|, so that an integral that cancels to ~0 converges too
    def within(change: FloatArray, total: FloatArray, share: float) -> bool:
        return bool(abs(change[0]) <= CONVERGED * share * max(total[1], 1e-300))

    sums, conv = refine_spans(pair_sums, ([u0, *bu, u1], [v0, *bv, v1]), start, within, budget=BUDGET)
    if not conv:
        _warn_unconverged("the surface quadrature", conv.error, conv.exhausted)
    return float(sums[0])


def _pair_sums(surface: Surface, integrand: Integrand, u_pieces: list[Piece], v_pieces: list[Piece]) -> FloatArray:
    """[∬ f, ∬ |f|] over every pair of pieces (lo, hi, panels) in u and v: (len(u_pieces), len(v_pieces), 2)."""
    (us, wu, su), (vs, wv, sv) = piece_rules(u_pieces), piece_rules(v_pieces)
    rows = np.empty((us.size, len(v_pieces), 2))
    step = max(1, _CHUNK // vs.size)        # rows per block: memory stays bounded
    for i in range(0, us.size, step):
        block = slice(i, i + step)
        f = integrand(surface.grid(us[block], vs), surface.grid_derivatives(us[block], vs)) * wv
        rows[block, :, 0] = np.add.reduceat(f, sv, axis=1)
        rows[block, :, 1] = np.add.reduceat(np.abs(f), sv, axis=1)
    rows *= wu[:, None, None]
    out: FloatArray = np.add.reduceat(rows, su, axis=0)
    return out


def _check_surface(surface: object) -> Surface:
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    return surface


def area(surface: Surface, n: Any = None) -> float:
    """Surface area A = ∬ |Q_u x Q_v| du dv.

    Integrates the length of the normal of Eq. 6-13 by composite Gauss-Legendre quadrature
    (``ORDER`` nodes per panel, panels aligned with ``surface.breakpoints()``; see the module
    docstring). For a ``Revolution`` |Q_t x Q_phi| does not depend on phi, so A = angle ∫ rho
    sqrt(z'^2 + rho'^2) dt over the profile (Pappus-Guldin), a 1-D quadrature.

    Parameters
    ----------
    surface : Surface
        Any parasurf surface.
    n : int or (int, int), optional
        Panels per breakpoint span in u and v (for a revolution the first entry, in t). None
        (default) refines automatically until two successive estimates agree to ``CONVERGED``.

    Returns
    -------
    float
        The area (units of length squared).

    Examples
    --------
    >>> from parasurf.analytic.surfaces.quadrics import Sphere
    >>> import math
    >>> abs(area(Sphere(2.0)) - 16 * math.pi) < 1e-12
    True
    """
    surface = _check_surface(surface)
    panels = _panels_arg(n) if n is not None else None
    if isinstance(surface, Revolution):
        return _revolution_area(surface, panels)
    return _integrate(surface, lambda q, d: v3.norm(v3.cross(d.Qu, d.Qv)), panels)


def _profile_integral(rev: Revolution, f: Callable[[FloatArray], FloatArray], n: Any) -> float:
    """∫ f(t) dt over the profile, panels broken at its breakpoints and axis touches."""
    lo, hi = rev.profile.domain
    breaks = [float(x) for x in rev.breakpoints()[0]]
    fixed = _panels_arg(n)

    def estimate(p: int) -> Estimate:
        t, w = rule(lo, hi, breaks, p)
        vals = f(t)
        return float(w @ vals), float(w @ np.abs(vals))

    if fixed is not None:
        return estimate(fixed[0])[0]
    (cur, _), conv = refine(estimate, (2,), (len(breaks) + 1,),
                            lambda old, new: abs(new[0] - old[0]) <= CONVERGED * max(new[1], 1e-300),
                            budget=PROFILE_BUDGET, change=lambda old, new: abs(new[0] - old[0]))
    if not conv:
        _warn_unconverged("the profile quadrature", conv.error, conv.exhausted)
    return cur


def _revolution_area(rev: Revolution, n: Any) -> float:
    """A = angle ∫ rho sqrt(z'^2 + rho'^2) dt (Pappus-Guldin; |Q_t x Q_phi| does not depend on phi).

    Written as sqrt(rho^2 z'^2 + (w . w' - z z')^2) with w = P - a, z = w . d, which stays smooth
    where the profile meets the axis and is right for profiles not coplanar with the axis too.
    """
    a, d = rev.axis_point, rev.axis_direction

    def f(t: FloatArray) -> FloatArray:
        w = rev.profile.evaluate(t) - a
        dw = rev.profile.derivative(t, 1)
        z, dz = w @ d, dw @ d
        radial = w - z[..., None] * d     # not |w|^2 - z^2, which cancels far along the axis
        rho2 = np.einsum("...i,...i->...", radial, radial)
        out: FloatArray = np.sqrt(rho2 * dz * dz + (np.einsum("...i,...i->...", w, dw) - z * dz) ** 2)
        return out

    return float(rev.angle) * _profile_integral(rev, f, n)


# -- closedness --------------------------------------------------------------
def _is_full_turn(rev: Revolution) -> bool:
    return abs(float(rev.angle) - 2 * math.pi) <= 1e-12 * 2 * math.pi


def _revolution_closed(rev: Revolution) -> bool:
    if not _is_full_turn(rev):
        return False
    lo, hi = rev.profile.domain
    ends = rev.profile.evaluate(np.array([lo, hi]))
    tol = _CLOSED_TOL * max(rev.profile.extent(), 1e-300)
    if np.linalg.norm(ends[0] - ends[-1]) <= tol:
        return True
    _, rho2, _ = rev.axial_radial(np.array([lo, hi]))
    return bool(np.all(np.sqrt(rho2) <= tol))


def _edges_close(e0: FloatArray, e1: FloatArray, tol: float) -> bool:
    """True when opposite boundary edges e0, e1 (k, 3) make the surface closed in that direction."""
    def same(a: FloatArray, b: FloatArray) -> bool:
        return bool(np.max(v3.norm(a - b)) <= tol)

    def point(a: FloatArray) -> bool:
        return bool(np.max(v3.norm(a - a.mean(axis=0))) <= tol)

    return (same(e0, e1) or same(e0, e1[::-1]) or (point(e0) and point(e1))
            or (same(e0, e0[::-1]) and same(e1, e1[::-1])))


def is_closed(surface: Surface) -> bool:
    """Whether ``surface`` bounds a volume (rules in ``docs/analytic.md``, "Measures").

    A full-turn revolution whose profile is closed or ends on the axis; any other surface whose
    opposite parameter edges are glued (either direction), collapse to poles or fold onto
    themselves, tested on 65 samples per edge against 1e-9 of ``surface.extent()``; a
    ``TransformedSurface`` when its base is.

    Parameters
    ----------
    surface : Surface

    Returns
    -------
    bool
    """
    surface = _check_surface(surface)
    if isinstance(surface, TransformedSurface):
        m = np.asarray(surface.matrix)[:3, :3]
        return abs(float(np.linalg.det(m))) > 0 and is_closed(surface.base)
    if isinstance(surface, Revolution):
        return _revolution_closed(surface)
    (u0, u1), (v0, v1) = surface.domain
    us = np.linspace(u0, u1, _CLOSED_SAMPLES)
    vs = np.linspace(v0, v1, _CLOSED_SAMPLES)
    q = surface.grid(us, vs)
    tol = _CLOSED_TOL * max(surface.extent(), 1e-300)
    return _edges_close(q[0], q[-1], tol) and _edges_close(q[:, 0], q[:, -1], tol)


# -- volume ------------------------------------------------------------------
def _revolution_volume(rev: Revolution, n: Any) -> float:
    """V = pi |∫ rho^2 z' dt| (the disc integral; Pappus for closed profiles)."""
    def f(t: FloatArray) -> FloatArray:
        _, rho2, dz = rev.axial_radial(t)
        return rho2 * dz
    return abs(math.pi * _profile_integral(rev, f, n))


def volume(surface: Surface, n: Any = None) -> float | None:
    """Volume enclosed by a closed surface, or None for an open one.

    Implements the divergence theorem V = 1/3 ∬ (Q - c) · (Q_u x Q_v) du dv (normal of
    Eq. 6-13), sign-normalised; for a closed ``Revolution`` the disc integral
    V = pi |∫ rho^2 z' dt| of its profile (Pappus' theorem for closed profiles).

    Parameters
    ----------
    surface : Surface
    n : int or (int, int), optional
        Panels per breakpoint span (the first entry for the 1-D profile integral of a
        revolution); None refines automatically.

    Returns
    -------
    float or None
        The enclosed volume, or None when ``is_closed(surface)`` is False.

    Examples
    --------
    >>> from parasurf.analytic.surfaces.quadrics import Sphere
    >>> import math
    >>> abs(volume(Sphere(1.0)) - 4 * math.pi / 3) < 1e-12
    True
    """
    surface = _check_surface(surface)
    if n is not None:
        _panels_arg(n)
    if not is_closed(surface):
        return None
    if isinstance(surface, TransformedSurface):
        det = abs(float(np.linalg.det(np.asarray(surface.matrix)[:3, :3])))
        base = volume(surface.base, n)
        return None if base is None else det * base
    if isinstance(surface, Revolution):
        return _revolution_volume(surface, n)
    (u0, u1), (v0, v1) = surface.domain
    centre = surface.grid(np.linspace(u0, u1, 9), np.linspace(v0, v1, 9)).reshape(-1, 3).mean(axis=0)

    def flux(q: FloatArray, d: Derivatives) -> FloatArray:
        out: FloatArray = v3.dot(q - centre, v3.cross(d.Qu, d.Qv)) / 3.0
        return out

    return abs(_integrate(surface, flux, n))
