"""Volume and area of the closed solids parasurf builds, from the formulas, never from a B-rep.

* Solids of revolution, any angle (capped): Pappus over the meridian region closed by the axis;
  cylinders and cone frusta in closed form.
* Surfaces closed in one direction whose open edges are closed planar curves (sweeps, path
  sweeps, ruled lofts of closed sections), and closed surfaces: the divergence theorem over the
  analytic surface plus the planar caps.
* Sheets thickened by t: Steiner's formula from the text's H and K (Eq. 6-45 to 6-48) for the
  volume and the offset sheets, plus the ruled rim strips along the open edges.

Each figure is a composite Gauss-Legendre quadrature (:mod:`parasurf.analytic.quadrature`) on
panels aligned with ``Surface.breakpoints()``, refined until it changes by at most ``rtol``,
so the cross-check can hold a B-rep to it. numpy only.
"""
from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import _validate, differential, quadrature
from ._types import FloatArray
from .base import Derivatives, Surface, TransformedSurface
from .surfaces.quadrics import Cone, Cylinder
from .surfaces.revolution import Revolution

__all__ = ["FaceMeasure", "SolidMeasures", "solid_measures", "SIDES"]

#: default relative agreement of two successive refinements that ends the refinement
RTOL = 1e-13
_CHUNK = 1 << 16
#: samples per edge for the closedness / planarity decisions, and their relative tolerance
_EDGE_SAMPLES = 257
_GEOM_TOL = 1e-9
#: samples per direction of the principal curvatures for the thickness limit
_REACH_SAMPLES = 257
#: the offset interval per unit thickness, by side (material along +n for "outside")
SIDES = {"outside": (0.0, 1.0), "inside": (-1.0, 0.0), "both": (-0.5, 0.5)}

_Range = tuple[float, float]
_Breaks = tuple[list[float], list[float]]
#: an integrand on quadrature nodes: f(ts) -> (m, n) or f(us, vs) -> (m, nu, nv)
_Integrand = Callable[..., FloatArray]
#: integrals (m,) -> the figures whose convergence ends the refinement
_Reduce = Callable[[FloatArray], Any]


@dataclass(frozen=True)
class FaceMeasure:
    """One face (or family of faces) of a solid's boundary.

    Attributes
    ----------
    name : str
        What the face is, in the surface's parameter names ("lateral", "cap t = 0",
        "meridian caps phi = 0, angle", "offset sheet tau = 1.5", "rim strip u = 1", ...).
    area : float
    """

    name: str
    area: float


@dataclass(frozen=True)
class SolidMeasures:
    """Volume and boundary area of a solid, from its formulas.

    Attributes
    ----------
    volume : float
        Enclosed volume (> 0).
    area : float
        Total boundary area, the sum of ``parts``.
    parts : tuple of FaceMeasure
        The boundary faces and their areas.
    error_estimate : float
        Estimated relative error of ``volume`` and ``area``: the largest relative change of
        a figure at the last panel doubling of any of the quadratures (conservative: the
        returned, finer estimate is usually far better). 0 for closed forms.
    method : str
        ``"closed form"``, ``"pappus"``, ``"divergence"`` or ``"steiner"``.
    offsets : (float, float) or None
        For a thickened sheet the offset interval [tau0, tau1] along the unit normal
        n = Q_u x Q_v / |Q_u x Q_v| (Eq. 6-13) that the material occupies; None otherwise.
    """

    volume: float
    area: float
    parts: tuple[FaceMeasure, ...]
    error_estimate: float
    method: str
    offsets: tuple[float, float] | None = None


def _measures(volume: float, parts: Sequence[FaceMeasure], errors: float, method: str,
              offsets: tuple[float, float] | None = None) -> SolidMeasures:
    parts = tuple(parts)
    area = math.fsum(p.area for p in parts)
    return SolidMeasures(float(volume), float(area), parts, float(errors), method, offsets)


# -- quadrature ----------------------------------------------------------------
def _start(breaks: Sequence[float]) -> int:
    # one panel per span where there are many spans, else enough for 4 panels
    return 1 if len(breaks) >= 3 else max(2, -(-4 // (len(breaks) + 1)))


def _grid_integrals(f: _Integrand, ranges: Sequence[_Range], breaks: Sequence[Sequence[float]],
                    panels: Sequence[int]) -> FloatArray:
    """Integrals of f on the composite rule, (m,): f(ts) gives (m, n) in 1-D, f(us, vs) (m, nu, nv) in 2-D."""
    rules = [quadrature.rule(lo, hi, b, p) for (lo, hi), b, p in zip(ranges, breaks, panels)]
    if len(rules) == 1:
        (x, w), = rules
        return np.asarray(f(x) @ w, dtype=float)
    (us, wu), (vs, wv) = rules
    step = max(1, _CHUNK // vs.size)           # rows per block: memory stays bounded
    total = 0.0
    for i in range(0, us.size, step):
        total = total + np.einsum("kij,i,j->k", f(us[i:i + step], vs), wu[i:i + step], wv)
    return np.asarray(total, dtype=float)


def _integrate(f: _Integrand, ranges: Sequence[_Range], breaks: Sequence[Sequence[float]], reduce: _Reduce,
               rtol: float, what: str) -> tuple[FloatArray, FloatArray, float]:
    """Integrals of ``f`` over ``ranges`` (one or two directions), refined until ``reduce(integrals)`` settles.

    :func:`parasurf.analytic.quadrature.refine` doubles the panels per span of each direction
    in turn (each stops on its own, so a revolution's constant phi costs nothing) until a
    doubling changes every figure by at most ``rtol`` of its value. Returns
    (integrals (m,), figures (k,), error), the error the relative change of the figures at
    the last doubling (NaN if the budget allowed none).
    """
    def estimate(*panels: int) -> tuple[FloatArray, FloatArray]:
        ints = _grid_integrals(f, ranges, breaks, panels)
        return ints, np.asarray(reduce(ints), dtype=float)

    def change(old: tuple[FloatArray, FloatArray], new: tuple[FloatArray, FloatArray]) -> float:
        return _relative(np.abs(new[1] - old[1]), new[1])

    (ints, fig), conv = quadrature.refine(estimate, [_start(b) for b in breaks], [len(b) + 1 for b in breaks],
                                          lambda old, new: change(old, new) <= rtol, change=change)
    if not conv:
        warnings.warn(f"solids: the {what} quadrature did not converge to {rtol:g} ({conv.exhausted} reached, "
                      f"last change {conv.error:.3g}); the finest estimate is returned", RuntimeWarning, stacklevel=4)
    return ints, fig, conv.error


def _line_integrals(f: _Integrand, lo: float, hi: float, breaks: Sequence[float], reduce: _Reduce, rtol: float,
                    what: str) -> tuple[FloatArray, FloatArray, float]:
    """1-D :func:`_integrate`: f(ts) returns (m, len(ts))."""
    return _integrate(f, ((lo, hi),), (breaks,), reduce, rtol, what)


def _breaks(surface: Surface) -> tuple[list[float], list[float]]:
    """Interior breakpoints in u and v (knots, polyline vertices, axis touches): panel edges."""
    bu, bv = surface.breakpoints()
    return [float(x) for x in bu], [float(x) for x in bv]


def _relative(errors: Any, figures: Any) -> float:
    figures = np.maximum(np.abs(np.asarray(figures, dtype=float)), 1e-300)
    return float(np.max(np.asarray(errors, dtype=float) / figures))


# -- geometry helpers ----------------------------------------------------------
def _size(points: FloatArray) -> float:
    pts = points.reshape(-1, 3)
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(np.einsum("...i,...i->...", a, b), dtype=np.float64)


def _plane_deviation(points: FloatArray) -> float:
    """Largest distance of ``points`` (n, 3) from their best-fit plane."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    return float(np.abs(centred @ vt[-1]).max())


# -- the open edges of the parameter rectangle ------------------------------------
@dataclass(frozen=True)
class _Edge:
    """An open boundary edge of the parameter rectangle (neither glued to its opposite nor a pole).

    ``fixed`` is 0 for an edge u = value (it runs along v) and 1 for v = value (along u);
    ``sign`` is +1 where the counter-clockwise boundary of the rectangle -- the boundary of
    the surface oriented by Q_u x Q_v (Stokes) -- runs along the increasing parameter.
    """

    fixed: int
    value: float
    sign: float
    name: str

    def params(self, s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(u, v) of the edge points at edge parameters ``s``."""
        c = np.full(s.shape, self.value)
        return (c, s) if self.fixed == 0 else (s, c)

    def span(self, surface: Surface, breaks: _Breaks) -> tuple[_Range, list[float]]:
        """Parameter interval and interior breakpoints along the edge."""
        run = 1 - self.fixed
        return surface.domain[run], list(breaks[run])

    def jet(self, surface: Surface, s: FloatArray) -> tuple[FloatArray, Derivatives, FloatArray]:
        """Points, derivatives and tangent d/ds of the edge at ``s``."""
        u, v = self.params(s)
        d = surface.derivatives(u, v)
        return surface.evaluate(u, v), d, (d.Qv if self.fixed == 0 else d.Qu)


def _same(a: FloatArray, b: FloatArray, tol: float) -> bool:
    return bool(np.max(np.linalg.norm(a - b, axis=-1)) <= tol)


def _is_point(a: FloatArray, tol: float) -> bool:
    return _same(a, a.mean(axis=0), tol)


def _open_edges(surface: Surface) -> tuple[list[_Edge], float]:
    """The open, non-degenerate boundary edges of ``surface`` and its size (sample bounding box).

    A pair of opposite edges is no boundary when the edges are glued (same curve, either
    direction: a seam), trace the same curve parametrised differently, or both fold onto
    themselves; a single edge is none when it collapses to a point (a pole) or folds onto
    itself. Decided on ``_EDGE_SAMPLES`` samples per edge against ``_GEOM_TOL`` of the
    surface's extent.
    """
    (u0, u1), (v0, v1) = surface.domain
    q = surface.grid(np.linspace(u0, u1, _EDGE_SAMPLES), np.linspace(v0, v1, _EDGE_SAMPLES))
    size = surface.extent()
    tol = _GEOM_TOL * max(size, 1e-300)
    nu, nv = surface.param_names
    edges: list[_Edge] = []
    for fixed, (e0, e1), (lo, hi), name in ((0, (q[0], q[-1]), (u0, u1), nu), (1, (q[:, 0], q[:, -1]), (v0, v1), nv)):
        if _same(e0, e1, tol) or _same(e0, e1[::-1], tol):
            continue
        pair = [_Edge(fixed, value, sign, f"{name} = {value:g}")
                for e, value, sign in ((e0, lo, 1.0 - 2 * (fixed == 0)), (e1, hi, 2.0 * (fixed == 0) - 1.0))
                if not (_is_point(e, tol) or _same(e, e[::-1], tol))]
        if len(pair) == 2 and _same_point_set(surface, pair[0], pair[1], tol):
            continue
        edges.extend(pair)
    return edges, size


def _same_point_set(surface: Surface, a: _Edge, b: _Edge, tol: float) -> bool:
    """Whether edge b runs over the curve of edge a, parametrised differently.

    A sweep along a closed non-planar path with a rotation-minimizing frame comes back with
    its section turned (the frame's holonomy): the surface is closed there, although the
    end edges differ point by point. Each of 65 points of b is projected onto a (nearest
    of ``_EDGE_SAMPLES`` samples, then Newton steps on |gamma_a(s) - p|^2).
    """
    lo, hi = surface.domain[1 - a.fixed]
    grid = np.linspace(lo, hi, _EDGE_SAMPLES)
    pa = surface.evaluate(*a.params(grid))
    pb = surface.evaluate(*b.params(np.linspace(lo, hi, 65)))
    s = grid[np.argmin(np.linalg.norm(pb[:, None, :] - pa[None, :, :], axis=-1), axis=1)]
    for _ in range(8):
        q, d, tangent = a.jet(surface, s)
        r = q - pb
        slope = _dot(tangent, tangent) + _dot(r, d.Qvv if a.fixed == 0 else d.Quu)
        step = np.where(slope > 0, _dot(r, tangent) / np.where(slope > 0, slope, 1.0), 0.0)
        s = np.clip(s - step, lo, hi)
    gap = np.linalg.norm(surface.evaluate(*a.params(s)) - pb, axis=-1)
    return bool(gap.max() <= tol)


# -- capped and closed surfaces: the divergence theorem ------------------------------
def _cap(surface: Surface, edge: _Edge, breaks: _Breaks, centre: FloatArray, size: float,
         rtol: float) -> tuple[FaceMeasure, float, float]:
    """The planar cap bounded by ``edge``: (FaceMeasure, its flux (p - c) . a, relative error).

    The vector area a = 1/2 ∮ (gamma - p) x dgamma of the edge curve gamma, traversed
    against the surface's boundary orientation so that the cap continues the orientation of
    Q_u x Q_v; on the plane through p, ∬_cap (Q - c) . n dA = (p - c) . a exactly.
    """
    (lo, hi), brk = edge.span(surface, breaks)
    pts = surface.evaluate(*edge.params(np.linspace(lo, hi, _EDGE_SAMPLES)))
    tol = _GEOM_TOL * max(size, 1e-300)
    gap = float(np.linalg.norm(pts[0] - pts[-1]))
    if gap > tol:
        raise ValueError(f"surface: the edge {edge.name} is not a closed curve (its ends are {gap:.3g} apart), "
                         "so no planar cap closes it; this surface bounds no solid")
    dev = _plane_deviation(pts)
    if dev > tol:
        raise ValueError(f"surface: the closed edge {edge.name} is not planar ({dev:.3g} off its best-fit plane), "
                         "so it cannot be capped with a planar face")
    p = pts.mean(axis=0)

    def f(s: FloatArray) -> FloatArray:
        q, _, tangent = edge.jet(surface, s)
        return np.asarray(0.5 * np.cross(q - p, tangent).T, dtype=np.float64)

    vec, fig, err = _line_integrals(f, lo, hi, brk, lambda a: [np.linalg.norm(a)], rtol, f"cap {edge.name}")
    a = -edge.sign * vec
    return FaceMeasure(f"cap {edge.name}", float(fig[0])), float((p - centre) @ a), err


def _capped_generic(surface: Surface, caps: bool, rtol: float) -> SolidMeasures:
    """V = 1/3 (∬ (Q - c) . (Q_u x Q_v) du dv + sum over caps of (p - c) . a), sign-normalised.

    The divergence theorem over the closed boundary: the analytic surface (normal of
    Eq. 6-13) plus a planar cap on every open edge, which must be a closed planar curve.
    """
    edges, size = _open_edges(surface)
    if edges and not caps:
        raise ValueError(f"surface: this {type(surface).__name__} is open along {', '.join(e.name for e in edges)}; "
                         "pass caps=True to close it with planar caps")
    breaks = _breaks(surface)
    (u0, u1), (v0, v1) = surface.domain
    centre = surface.grid(np.linspace(u0, u1, 9), np.linspace(v0, v1, 9)).reshape(-1, 3).mean(axis=0)
    cap_parts, flux, errs = [], 0.0, []
    for edge in edges:
        part, cap_flux, err = _cap(surface, edge, breaks, centre, size, rtol)
        cap_parts.append(part)
        flux += cap_flux
        errs.append(err)

    def f(us: FloatArray, vs: FloatArray) -> FloatArray:
        d = surface.grid_derivatives(us, vs)
        n = np.cross(d.Qu, d.Qv)
        return np.stack([np.linalg.norm(n, axis=-1), _dot(surface.grid(us, vs) - centre, n)])

    ints, fig, err = _integrate(f, surface.domain, breaks, lambda i: [i[0], (i[1] + flux) / 3.0], rtol, "lateral")
    if not abs(fig[1]) > 0:
        raise ValueError(f"surface: this {type(surface).__name__} and its caps enclose no volume")
    parts = [FaceMeasure("lateral", float(fig[0]))] + cap_parts
    return _measures(abs(fig[1]), parts, np.max([err] + errs), "divergence")


@functools.singledispatch
def _capped(surface: Surface, caps: bool, rtol: float) -> SolidMeasures:
    """The solid bounded by ``surface`` and its planar caps; a registry by surface type."""
    return _capped_generic(surface, caps, rtol)


@_capped.register
def _capped_transformed(surface: TransformedSurface, caps: bool, rtol: float) -> SolidMeasures:
    """A similarity (rotation, reflection, uniform scale s) scales the base's figures by s^3 and s^2;
    any other affine map is measured on the moved surface itself."""
    m3 = np.asarray(surface.matrix, dtype=float)[:3, :3]
    det = float(np.linalg.det(m3))
    if not abs(det) > 0:
        raise ValueError("surface: the TransformedSurface's matrix is singular (it flattens the surface)")
    s2 = abs(det) ** (2.0 / 3.0)
    if not np.allclose(m3 @ m3.T, s2 * np.eye(3), rtol=0.0, atol=1e-12 * s2):
        return _capped_generic(surface, caps, rtol)
    base = _capped(surface.base, caps, rtol)
    s3 = abs(det)
    parts = tuple(FaceMeasure(p.name, p.area * s2) for p in base.parts)
    return replace(base, volume=base.volume * s3, area=base.area * s2, parts=parts)


# -- solids of revolution: Pappus -------------------------------------------------
@dataclass(frozen=True)
class _Meridian:
    """What the capped revolution needs to know about a profile and its axis.

    ``radial`` is the unit vector of the half-plane through the axis that holds the profile
    (``coplanar``), ``ends`` the (axial, radial) coordinates of the profile's end points
    (radial 0 on the axis), ``tol`` the length below which two points coincide.
    """

    coplanar: bool
    crossing: bool
    closed: bool
    radial: np.ndarray
    ends: tuple[tuple[float, float], tuple[float, float]]
    tol: float


def _meridian(rev: Revolution) -> _Meridian:
    """Sample the profile in axial / radial coordinates about the axis (1025 points)."""
    pts = rev.profile.evaluate(np.linspace(*rev.profile.domain, 1025))
    w = pts - rev.axis_point
    z = w @ rev.axis_direction
    r = w - z[:, None] * rev.axis_direction
    rho = np.linalg.norm(r, axis=-1)
    tol = _GEOM_TOL * max(_size(pts), float(rho.max()), 1e-300)
    k = int(np.argmax(rho))
    if not rho[k] > tol:
        raise ValueError("surface: the profile lies on the axis of revolution; it sweeps no solid")
    radial = r[k] / rho[k]
    coplanar = float(np.linalg.norm(np.cross(r, radial), axis=-1).max()) <= tol
    crossing = coplanar and float((r @ radial).min()) < -tol
    rho = np.where(rho <= tol, 0.0, rho)
    closed = float(np.linalg.norm(w[0] - w[-1])) <= tol
    ends = ((float(z[0]), float(rho[0])), (float(z[-1]), float(rho[-1])))
    return _Meridian(coplanar, crossing, closed, radial, ends, tol)


def _profile_integrals(rev: Revolution, mer: _Meridian, rtol: float) -> tuple[FloatArray, FloatArray, float]:
    """∫ rho^2 z' dt, ∫ rho z' dt and ∫ sqrt(rho^2 z'^2 + (w . w' - z z')^2) dt over the profile.

    w = P - a0, z = w . d its axial and rho its radial coordinate (signed, in the half-plane,
    when the profile is coplanar with the axis). The first is the disc integral
    (V = pi |∫ rho^2 z'| for the full turn), the second the meridian region's area by
    Green's theorem (the closing segments, radial or on the axis, add nothing to ∫ rho dz),
    the third |Q_t x Q_phi| (Eq. 6-13), which does not depend on phi.
    """
    a, d = rev.axis_point, rev.axis_direction

    def f(t: FloatArray) -> FloatArray:
        w = rev.profile.evaluate(t) - a
        dw = rev.profile.derivative(t, 1)
        z, dz = w @ d, dw @ d
        radial = w - z[..., None] * d               # not |w|^2 - z^2, which cancels far along the axis
        rho2 = _dot(radial, radial)
        rho = w @ mer.radial if mer.coplanar else np.sqrt(rho2)
        lateral = np.sqrt(rho2 * dz * dz + (_dot(w, dw) - z * dz) ** 2)
        return np.stack([rho2 * dz, rho * dz, lateral])

    lo, hi = rev.profile.domain
    return _line_integrals(f, lo, hi, _breaks(rev)[0], np.abs, rtol, "profile")


def _end_faces(rev: Revolution, mer: _Meridian) -> list[FaceMeasure]:
    """Discs (sectors for a partial turn) swept by the radial segments closing an open profile."""
    if mer.closed:
        return []
    (z0, r0), (z1, r1) = mer.ends
    half = 0.5 * rev.angle
    # both ends at one height: the two closing segments overlap and only their difference is a face
    area = half * abs(r0 * r0 - r1 * r1) if abs(z0 - z1) <= mer.tol else half * (r0 * r0 + r1 * r1)
    if not area > 0:
        return []
    return [FaceMeasure("end discs" if rev.is_full_turn else "end sectors", area)]


@_capped.register
def _capped_revolution(surface: Revolution, caps: bool, rtol: float) -> SolidMeasures:
    """Pappus: V = angle/2 |∫ rho^2 z' dt| = (angle / 2 pi) x the full-turn volume.

    The meridian region is bounded by the profile and, for an open profile, the radial
    segments from its ends to the axis and the axis between them. Area = lateral
    (angle ∫ |Q_t x Q_phi| dt) + 2 x meridian region (partial turn) + the discs or sectors
    the radial segments sweep.
    """
    mer = _meridian(surface)
    nt, nphi = surface.param_names
    if mer.crossing:
        raise ValueError("surface: the profile crosses the axis of revolution; its two sides sweep "
                         "intersecting regions, so it bounds no solid")
    full = surface.is_full_turn
    if not full and not mer.coplanar:
        raise ValueError("surface: a partial revolution is capped by planar meridian regions only when the "
                         "profile lies in a half-plane through the axis; this profile leaves that plane")
    ends = _end_faces(surface, mer)
    if (ends or not full) and not caps:
        raise ValueError(f"surface: this {type(surface).__name__} is open (a partial turn or a profile ending off "
                         "the axis); pass caps=True to close it with planar caps")
    ints, fig, err = _profile_integrals(surface, mer, rtol)
    angle = surface.angle
    parts = [FaceMeasure("lateral", angle * float(fig[2]))]
    if not full:
        parts.append(FaceMeasure(f"meridian caps {nphi} = 0, {angle:g}", 2.0 * float(fig[1])))
    return _measures(0.5 * angle * float(fig[0]), parts + ends, err, "pappus")


def _open_closed_form(surface: Surface) -> ValueError:
    return ValueError(f"surface: a {type(surface).__name__} is open at both ends; pass caps=True to close it "
                      "with its end discs")


@_capped.register
def _capped_cylinder(surface: Cylinder, caps: bool, rtol: float) -> SolidMeasures:
    """V = pi r^2 L; area 2 pi r L + 2 pi r^2 (the end discs)."""
    if not caps:
        raise _open_closed_form(surface)
    r, length = surface.r, surface.length
    parts = [FaceMeasure("lateral", 2.0 * math.pi * r * length), FaceMeasure("end discs", 2.0 * math.pi * r * r)]
    return _measures(math.pi * r * r * length, parts, 0.0, "closed form")


@_capped.register
def _capped_cone(surface: Cone, caps: bool, rtol: float) -> SolidMeasures:
    """V = pi L (r1^2 + r1 r2 + r2^2) / 3; area pi (r1 + r2) slant + pi r1^2 + pi r2^2."""
    if not caps:
        raise _open_closed_form(surface)
    r1, r2, length = surface.r1, surface.r2, surface.length
    slant = math.hypot(length, r2 - r1)
    parts = [FaceMeasure("lateral", math.pi * (r1 + r2) * slant)]
    parts += [FaceMeasure(f"end disc t = {t}", math.pi * r * r) for t, r in ((0, r1), (1, r2)) if r > 0]
    return _measures(math.pi * length * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0, parts, 0.0, "closed form")


# -- thickened sheets: Steiner's formula -------------------------------------------
def _offset_interval(thickness: float, side: str) -> tuple[float, float]:
    """[tau0, tau1] along the unit normal; a negative thickness takes the other side, as brep.build does."""
    lo, hi = SIDES[side]
    a, b = lo * thickness, hi * thickness
    return (min(a, b) + 0.0, max(a, b) + 0.0)


def _check_reach(surface: Surface, thickness: float, side: str, taus: tuple[float, float]) -> None:
    """Refuse an offset that reaches a centre of curvature: 1 - k tau > 0 for every principal k, tau.

    The area element of the offset sheet Q + tau n is (1 - k_min tau)(1 - k_max tau) dA
    (Eq. 6-45, 6-46); both factors stay positive over [tau0, tau1] iff k tau < 1 at both
    ends. Checked on a ``_REACH_SAMPLES``^2 grid (boundaries included; degenerate points,
    whose curvature is undefined, are skipped), so a curvature peak between samples can
    escape it.
    """
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, _REACH_SAMPLES), np.linspace(v0, v1, _REACH_SAMPLES)
    c = differential.grid_curvature(surface, us, vs)
    reach = np.full(c.K.shape, -np.inf)
    for k in (c.k_min, c.k_max):
        for tau in taus:
            reach = np.fmax(reach, k * tau)
    i, j = np.unravel_index(int(np.argmax(reach)), reach.shape)
    if not reach[i, j] >= 1.0:
        return
    worst = next(k[i, j] for k in (c.k_min, c.k_max) if any(k[i, j] * tau >= 1.0 for tau in taus))
    limit = abs(thickness) / float(reach[i, j])
    nu, nv = surface.param_names
    raise ValueError(f"thickness: expected at most {limit:.6g} on side {side!r} (1/|k| for the principal curvature "
                     f"k = {worst:.6g} at {nu} = {us[i]:.6g}, {nv} = {vs[j]:.6g}, where the offset sheet would reach "
                     f"the centre of curvature and fold), got {thickness:g}")


def _check_creases(surface: Surface, breaks: _Breaks) -> None:
    """Refuse a sheet whose unit normal jumps across a breakpoint line (a crease).

    Steiner's formula integrates smooth offsets; at a crease the offsets of the two sides
    part or overlap by a wedge that depends on how the builder joins them (arc, mitre), so
    the sheet's figure would not be the solid's. The normals just before and after each
    interior breakpoint (1e-9 of the domain away, 65 points along it) are compared; a
    smooth surface turns there by ~1e-9 x curvature x size, a crease by its angle.
    """
    for axis in (0, 1):
        lo, hi = surface.domain[axis]
        across = np.linspace(*surface.domain[1 - axis], 65)
        for b in breaks[axis]:
            normals = []
            for x in (b - 1e-9 * (hi - lo), b + 1e-9 * (hi - lo)):
                at = np.full(across.shape, x)
                normals.append(surface.normal(*((at, across) if axis == 0 else (across, at))))
            cosines = np.clip(_dot(normals[0], normals[1]), -1.0, 1.0)
            turn = float(np.nanmax(np.arccos(cosines))) if np.isfinite(cosines).any() else 0.0
            if turn > 1e-6:
                raise ValueError(f"thickness: the sheet has a crease along {surface.param_names[axis]} = {b:g} "
                                 f"(its normal turns by {math.degrees(turn):.4g} degrees there); Steiner's formula "
                                 "needs a continuous normal -- thicken each smooth piece, or round the crease")


def _sheet_integrals(surface: Surface, breaks: _Breaks, taus: _Range,
                     rtol: float) -> tuple[FloatArray, FloatArray, float]:
    """∬ [1, H, K] |Q_u x Q_v| du dv (Eq. 6-47, 6-48), converged on the volume and the two sheets."""
    def f(us: FloatArray, vs: FloatArray) -> FloatArray:
        d = surface.grid_derivatives(us, vs)
        c = differential.curvature_from_derivatives(d)
        w = np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1)
        # degenerate points (poles) have no curvature but also no area
        return np.stack([w, np.nan_to_num(c.H * w), np.nan_to_num(c.K * w)])

    return _integrate(f, surface.domain, breaks, lambda i: _steiner_figures(i, taus), rtol, "Steiner")


def _steiner_figures(integrals: FloatArray, taus: _Range) -> list[float]:
    """[V, A(tau0), A(tau1)] from A0 = ∬ dA, M = ∬ H dA, G = ∬ K dA.

    V = ∬ ∫_tau0^tau1 (1 - 2 H tau + K tau^2) dtau dA = A0 D1 - M D2 + G D3 / 3 with
    Dk = tau1^k - tau0^k (for [0, t]: ∬ (t - H t^2 + K t^3 / 3) dA), and
    A(tau) = A0 - 2 M tau + G tau^2, the area of the offset sheet Q + tau n.
    """
    a0, m, g = integrals
    t0, t1 = taus
    vol = a0 * (t1 - t0) - m * (t1 ** 2 - t0 ** 2) + g * (t1 ** 3 - t0 ** 3) / 3.0
    return [vol] + [a0 - 2.0 * m * t + g * t * t for t in taus]


def _rim(surface: Surface, edge: _Edge, breaks: _Breaks, taus: _Range, rtol: float) -> tuple[FaceMeasure, float]:
    """Area of the ruled strip Q(s) + tau n(s), tau in [tau0, tau1], along an open edge.

    Its area element is |d/ds (Q + tau n)| ds dtau: d/ds (Q + tau n) = gamma' + tau n' is
    perpendicular to the unit normal n (gamma' is tangent, n' is perpendicular to a unit
    vector), so |(gamma' + tau n') x n| = |gamma' + tau n'|. n' = (N' - n (n . N')) / |N|
    with N = Q_u x Q_v and N' its derivative along the edge.
    """
    (lo, hi), brk = edge.span(surface, breaks)

    def f(ss: FloatArray, ts: FloatArray) -> FloatArray:
        _, d, tangent = edge.jet(surface, ss)
        big = np.cross(d.Qu, d.Qv)
        length = np.linalg.norm(big, axis=-1, keepdims=True)
        n = big / length
        if edge.fixed == 0:
            dbig = np.cross(d.Quv, d.Qv) + np.cross(d.Qu, d.Qvv)
        else:
            dbig = np.cross(d.Quu, d.Qv) + np.cross(d.Qu, d.Quv)
        dn = (dbig - n * _dot(n, dbig)[:, None]) / length
        strip = tangent[:, None, :] + ts[None, :, None] * dn[:, None, :]
        return np.asarray(np.linalg.norm(strip, axis=-1)[None], dtype=np.float64)

    _, fig, err = _integrate(f, ((lo, hi), taus), (brk, []), lambda i: i, rtol, f"rim {edge.name}")
    return FaceMeasure(f"rim strip {edge.name}", float(fig[0])), err


def _thickened(surface: Surface, thickness: float, side: str, rtol: float) -> SolidMeasures:
    """Steiner's formula for the sheet {Q + tau n : tau0 <= tau <= tau1} (see :func:`solid_measures`)."""
    taus = _offset_interval(thickness, side)
    breaks = _breaks(surface)
    _check_creases(surface, breaks)
    _check_reach(surface, thickness, side, taus)
    _, fig, err = _sheet_integrals(surface, breaks, taus, rtol)
    parts = [FaceMeasure("sheet (the surface itself)" if t == 0 else f"offset sheet tau = {t:g}", float(a))
             for t, a in zip(taus, fig[1:])]
    errs = [err]
    edges, _ = _open_edges(surface)
    for edge in edges:
        part, rim_err = _rim(surface, edge, breaks, taus, rtol)
        parts.append(part)
        errs.append(rim_err)
    return _measures(fig[0], parts, np.max(errs), "steiner", taus)


# -- the entry point ----------------------------------------------------------------
def solid_measures(surface: Surface, *, solid: bool | str = "auto", thickness: float | None = None,
                   side: str = "outside", caps: bool = True,
                   rtol: float = RTOL) -> SolidMeasures | None:
    """Volume and boundary area of the solid parasurf makes from ``surface``, from the formulas.

    Parameters
    ----------
    surface : Surface
    solid : {"auto", True, False}
        As ``Part(solid=...)``. Without ``thickness``: True measures the solid bounded by the surface and (with
        ``caps``) its planar caps, raising ``ValueError`` that says why when there is none;
        "auto" returns None instead of raising; False returns None (a sheet has no volume).
        With ``thickness`` it must not be True (as in ``brep.build``: one or the other).
    thickness : float, optional
        Thicken the sheet: material over the offsets Q + tau n, n = Q_u x Q_v / |Q_u x Q_v|
        (Eq. 6-13), tau in [0, t] ("outside", along n), [-t, 0] ("inside") or [-t/2, t/2]
        ("both"); a negative value takes the other side, as ``brep.build`` does. Refused
        (``ValueError`` naming ``thickness``, its limit and where) where an offset reaches a
        centre of curvature, |tau| k >= 1 for a principal curvature k bending that way.
    side : {"outside", "inside", "both"}
        Which side of the normal the material is on; only with ``thickness``.
    caps : bool
        Close open planar boundaries with planar faces: the meridian caps of a partial
        revolution, the end discs of a revolved open profile, cylinder or cone, the end
        sections of a sweep or ruled loft of closed curves. False accepts closed surfaces only.
    rtol : float
        Relative agreement of two successive quadrature refinements that ends them.

    Returns
    -------
    SolidMeasures or None

    Notes
    -----
    * Revolution through ``angle`` (Pappus): V = angle/2 |∫ rho^2 z' dt|, the meridian region
      closed by the axis; cylinders and cone frusta in closed form.
    * Any other surface closed in one direction (glued seam or poles) whose open edges are
      closed planar curves (sweeps, path sweeps, ruled lofts), or closed in both: the
      divergence theorem V = 1/3 ∮ (Q - c) . n dA over the surface plus the caps.
    * Thickened: the offset Q + tau n has the area element (1 - k_min tau)(1 - k_max tau) dA
      = (1 - 2 H tau + K tau^2) dA (Eq. 6-45, 6-46; H, K of Eq. 6-47, 6-48 signed towards n),
      so V = ∬ ∫_tau0^tau1 (1 - 2 H tau + K tau^2) dtau dA, i.e. ∬ (t - H t^2 + K t^3/3) dA
      "outside", ∬ (t + H t^2 + K t^3/3) dA "inside", ∬ (t + K t^3/12) dA "both" (H cancels).
      Area: the sheets at tau0 and tau1 (one of them the surface itself unless "both") plus
      the ruled rim strips along the open edges. Exact while the offsets do not meet.

    Examples
    --------
    >>> from parasurf.analytic.surfaces.quadrics import Sphere
    >>> m = solid_measures(Sphere(2.0), thickness=0.5)
    >>> round(m.volume / (4 / 3 * math.pi * (2.5 ** 3 - 2.0 ** 3)), 12), m.method
    (1.0, 'steiner')
    """
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    if not (solid is True or solid is False or (isinstance(solid, str) and solid == "auto")):
        raise ValueError(f"solid: expected True, 'auto' or False, got {solid!r}")
    if not (isinstance(side, str) and side in SIDES):
        raise ValueError(f"side: expected one of {', '.join(map(repr, SIDES))}, got {side!r}")
    if not isinstance(caps, bool | np.bool_):
        raise ValueError(f"caps: expected True or False, got {caps!r}")
    rtol = _validate.scalar("rtol", rtol, positive=True)
    if thickness is not None:
        thickness = _validate.scalar("thickness", thickness)
        if thickness == 0:
            raise ValueError("thickness: expected a non-zero thickness (or None), got 0")
        if solid is True:
            raise ValueError("solid, thickness: solid=True asks for the solid the surface itself bounds; "
                             "thickness= thickens the sheet -- give one or the other")
        return _thickened(surface, thickness, side, rtol)
    if solid is False:
        return None
    if solid is True:
        return _capped(surface, bool(caps), rtol)
    try:
        return _capped(surface, bool(caps), rtol)
    except ValueError:
        return None
