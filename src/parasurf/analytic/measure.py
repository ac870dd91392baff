"""Area, enclosed volume and closedness of analytic surfaces (numpy only).

Area
    A = ∬ |Q_u x Q_v| du dv, the surface element of Eq. 6-13's normal, integrated by
    composite Gauss-Legendre quadrature on the tensor grid (one ``grid_derivatives`` call per
    refinement).
Volume
    For a closed surface, by the divergence theorem
    V = 1/3 ∬ (Q - c) · (Q_u x Q_v) du dv (c any fixed point; the centre of the samples is used
    to keep cancellation small), sign-normalised so that V >= 0.
    For a closed :class:`~parasurf.analytic.revolution.Revolution` (turned through 2 pi) by the disc
    integral of the profile, V = pi |∫ rho(t)^2 z'(t) dt|, where z is the axial and rho the radial
    coordinate of P(t) about the axis; for a closed profile off the axis this is Pappus' theorem
    V = 2 pi A r̄. The integrand is a polynomial for polynomial profiles and a trigonometric
    polynomial for conics, so the quadrature is exact to rounding.

Which surfaces have a volume (``is_closed``)
    * a ``Revolution`` through 2 pi whose profile is closed or starts and ends on the axis
      (sphere, ellipsoid of revolution, torus, closed polygons or splines revolved);
    * any other surface whose parameter rectangle closes up: each pair of opposite boundary
      edges is glued (same or reversed direction), or both edges of the pair collapse to points
      (poles), or each edge folds onto itself. This covers the triaxial ellipsoid, helical or
      path sweeps of a closed profile along a closed path, and closed periodic patches. It is
      tested on 65 samples per edge against ``1e-9`` of the bounding-box diagonal;
    * a ``TransformedSurface`` is closed when its base is; its volume is |det M| times the base's.

    Open surfaces (cylinders, cones, paraboloids, patches, sweeps of open profiles ...) have no
    volume: ``volume`` returns None. A closed but self-intersecting surface gets its algebraic
    volume (each region counted with its winding number): for Ex. 6-3, whose ellipse crosses
    the axis, the two halves cancel and the volume is ~0 -- the cross-check's validity test,
    not ``volume``, is what flags such a surface.

Quadrature
    Panels are aligned with the surface's breakpoints (knots of B-spline patches and profiles,
    vertices of polylines), so the integrand is smooth on every panel. Each panel carries
    ``ORDER = 16`` Gauss-Legendre nodes (exact for polynomials of degree 31 per panel).
    With ``n=None`` the number of panels per span is doubled in u and in v in turn (starting at
    2 per span, at least 4 per direction) until doubling changes the estimate by at most
    ``CONVERGED = 1e-14`` times the integral of the integrand's absolute value (so that a
    signed integral which cancels to ~0 converges too) in both directions, or ``MAX_NODES``
    nodes per direction / ``MAX_POINTS`` grid points are reached (then a ``RuntimeWarning`` is
    issued and the finest estimate is returned). For a revolution the panels in t also break
    where the profile crosses the axis (|Q_t x Q_phi| has a kink there); for any surface they
    are graded geometrically towards isolated points where the normal vanishes (a cusp of a
    boundary curve, as on the ruled surface of Sec. 6-8), see ``_graded_breaks``.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from . import _validate as V
from .base import Surface, TransformedSurface, Curve, TransformedCurve

__all__ = ["area", "volume", "is_closed"]

#: Gauss-Legendre nodes per panel
ORDER = 16
#: relative agreement of successive refinements that ends the automatic refinement
CONVERGED = 1e-14
#: cap on quadrature nodes per parameter direction (automatic refinement)
MAX_NODES = 8192
#: cap on quadrature grid points (automatic refinement; evaluated in blocks of _CHUNK points)
MAX_POINTS = 1 << 22
_CHUNK = 1 << 17
_CLOSED_SAMPLES = 65
_CLOSED_TOL = 1e-9

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(ORDER)


# -- breakpoints -------------------------------------------------------------
def _unique_inside(values, lo: float, hi: float) -> list[float]:
    vals = np.asarray(values, dtype=float).ravel()
    eps = 1e-13 * max(1.0, abs(lo), abs(hi))
    inner = np.unique(vals[(vals > lo + eps) & (vals < hi - eps)])
    return [float(x) for x in inner]


def _curve_breaks(curve) -> list[float]:
    """Interior parameter values where ``curve`` may lose smoothness (knots, polyline vertices)."""
    if isinstance(curve, TransformedCurve):
        return _curve_breaks(curve.base)
    if not isinstance(curve, Curve):
        return []
    lo, hi = curve.domain
    knots = getattr(curve, "knots", None)
    if knots is not None:
        return _unique_inside(knots, lo, hi)
    if type(curve).__name__ == "Polyline":
        return _unique_inside(np.arange(math.floor(lo), math.ceil(hi) + 1), lo, hi)
    return []


def _map_breaks(breaks, src, dst) -> list[float]:
    (a0, a1), (b0, b1) = src, dst
    return [b0 + (x - a0) * (b1 - b0) / (a1 - a0) for x in breaks]


def _surface_breaks(surface: Surface) -> tuple[list[float], list[float]]:
    """Interior breakpoints in u and v of ``surface`` (duck-typed on the contract's attributes)."""
    if isinstance(surface, TransformedSurface):
        return _surface_breaks(surface.base)
    (u0, u1), (v0, v1) = surface.domain
    rev_cls = _revolution_class()
    if rev_cls is not None and isinstance(surface, rev_cls):
        # |Q_t x Q_phi| = rho |P'| ... has a kink where the profile crosses the axis (rho = 0)
        lo, hi = surface.profile.domain
        bu = _curve_breaks(surface.profile) + _axis_touches(surface)
        return _unique_inside(_map_breaks(bu, (lo, hi), (u0, u1)), u0, u1), []
    ku, kv = getattr(surface, "knots_u", None), getattr(surface, "knots_v", None)
    if ku is not None and kv is not None:
        return _unique_inside(ku, u0, u1), _unique_inside(kv, v0, v1)
    bu: list[float] = []
    bv: list[float] = []
    profile = getattr(surface, "profile", None)
    if isinstance(profile, Curve):
        bu = _map_breaks(_curve_breaks(profile), profile.domain, (u0, u1))
    path = getattr(surface, "path", None)
    if isinstance(path, Curve):
        bv = _map_breaks(_curve_breaks(path), path.domain, (v0, v1))
    c0, c1 = getattr(surface, "c0", None), getattr(surface, "c1", None)
    if isinstance(c0, Curve) and isinstance(c1, Curve):
        # Ruled: w runs along both curves (each mapped onto the w domain)
        bv = sorted(set(_map_breaks(_curve_breaks(c0), c0.domain, (v0, v1))
                        + _map_breaks(_curve_breaks(c1), c1.domain, (v0, v1))))
    names = (("c_u0", "c_u1"), ("c_0w", "c_1w"))
    if all(isinstance(getattr(surface, n, None), Curve) for pair in names for n in pair):
        # LinearCoons: u runs along c_u0, c_u1; w along c_0w, c_1w
        bu = sorted({b for n in names[0] for b in _map_breaks(_curve_breaks(getattr(surface, n)),
                                                              getattr(surface, n).domain, (u0, u1))})
        bv = sorted({b for n in names[1] for b in _map_breaks(_curve_breaks(getattr(surface, n)),
                                                              getattr(surface, n).domain, (v0, v1))})
    return _unique_inside(bu, u0, u1), _unique_inside(bv, v0, v1)


def _graded_breaks(normal_length, u_range, v_range, n: int = 129, levels: int = 18):
    """Extra panel edges grading towards isolated points where the normal vanishes.

    A cusp of a boundary curve (the ruled surface of Sec. 6-8) makes |Q_u x Q_v| vanish like
    the distance to one point: a conical kink that Gauss rules converge to only algebraically.
    Panels halving towards that point (``levels`` times) restore fast convergence. Points are
    found on an n x n grid (boundaries included) where |n| <= 1e-9 of its maximum and that
    are isolated -- not on a whole grid line of such points (a pole edge, whose integrand
    sin(theta) is smooth). ``normal_length(uu, vv)`` returns |Q_u x Q_v| on arrays.

    Returns
    -------
    (list of float, list of float)
        Extra breaks in u and in v (possibly empty).
    """
    (u0, u1), (v0, v1) = u_range, v_range
    us, vs = np.linspace(u0, u1, n), np.linspace(v0, v1, n)
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    with np.errstate(invalid="ignore"):
        a = np.nan_to_num(np.asarray(normal_length(uu, vv), dtype=float), nan=0.0)
    top = float(a.max()) if a.size else 0.0
    if not top > 0:
        return [], []
    sing = a <= 1e-9 * top
    isolated = sing & ~sing.all(axis=1, keepdims=True) & ~sing.all(axis=0, keepdims=True)
    if not isolated.any():
        return [], []
    bu: set[float] = set()
    bv: set[float] = set()
    for (lo, hi, coords, out) in ((u0, u1, us[np.nonzero(isolated.any(axis=1))[0]], bu),
                                  (v0, v1, vs[np.nonzero(isolated.any(axis=0))[0]], bv)):
        for c in coords:
            out.add(float(c))
            for k in range(1, levels + 1):
                h = (hi - lo) * 0.5 ** k
                for x in (c - h, c + h):
                    if lo < x < hi:
                        out.add(float(x))
    return sorted(bu), sorted(bv)


def _rule(lo: float, hi: float, breaks, per_span: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on [lo, hi], ``per_span`` panels per span."""
    edges = [lo, *breaks, hi]
    cuts = np.concatenate([np.linspace(a, b, per_span + 1)[:-1] for a, b in zip(edges[:-1], edges[1:])] + [[hi]])
    a, b = cuts[:-1, None], cuts[1:, None]
    x = 0.5 * (a + b) + 0.5 * (b - a) * _GL_NODES
    w = 0.5 * (b - a) * _GL_WEIGHTS
    return x.ravel(), w.ravel()


def _refine(estimate, start, spans, converged, *, max_nodes: int = MAX_NODES, max_points: int = MAX_POINTS):
    """Double the panels per span in u and in v in turn until each direction has converged.

    A revolution is constant in phi and a patch may be flat in one direction, so each
    direction stops refining on its own. ``estimate(pu, pv)`` gives a result for ``pu`` x
    ``pv`` panels per span; ``converged(old, new)`` says whether doubling changed it by
    less than the tolerance; ``spans`` counts the spans per direction. Returns
    ``(result, True)``, or ``(finest result, False)`` when the node caps are reached.
    """
    pu, pv = start
    cur = estimate(pu, pv)
    done = [False, False]
    while not all(done):
        for axis in (0, 1):
            if done[axis]:
                continue
            qu, qv = (2 * pu, pv) if axis == 0 else (pu, 2 * pv)
            nodes_u, nodes_v = ORDER * qu * spans[0], ORDER * qv * spans[1]
            if max(nodes_u, nodes_v) > max_nodes or nodes_u * nodes_v > max_points:
                return cur, False
            new = estimate(qu, qv)
            done[axis] = converged(cur, new)
            pu, pv, cur = qu, qv, new
    return cur, True


def _panels_arg(n) -> tuple[int, int] | None:
    if n is None:
        return None
    if isinstance(n, (tuple, list, np.ndarray)):
        if len(n) != 2:
            raise ValueError(f"n: expected an int or a pair (n_u, n_v) of panels per span, got {n!r}")
        return V.integer("n[0]", n[0], minimum=1), V.integer("n[1]", n[1], minimum=1)
    k = V.integer("n", n, minimum=1)
    return k, k


def _integrate(surface: Surface, integrand, n) -> float:
    """∬ integrand(Q, Derivatives) du dv with aligned composite Gauss-Legendre panels."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = _surface_breaks(surface)
    gu, gv = _graded_breaks(lambda a, b: np.linalg.norm(surface.normal(a, b, unit=False), axis=-1),
                            (u0, u1), (v0, v1))
    bu, bv = _unique_inside(bu + gu, u0, u1), _unique_inside(bv + gv, v0, v1)
    fixed = _panels_arg(n)

    def estimate(pu: int, pv: int) -> tuple[float, float]:
        us, wu = _rule(u0, u1, bu, pu)
        vs, wv = _rule(v0, v1, bv, pv)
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
    # one panel per span to start where there are many spans (knots, grading), else two
    pu = 1 if len(bu) >= 3 else max(2, -(-4 // (len(bu) + 1)))
    pv = 1 if len(bv) >= 3 else max(2, -(-4 // (len(bv) + 1)))
    # relative to the integral of |f|, so that an integral that cancels to ~0 converges too
    (total, _), ok = _refine(estimate, (pu, pv), (len(bu) + 1, len(bv) + 1),
                             lambda old, new: abs(new[0] - old[0]) <= CONVERGED * max(new[1], 1e-300))
    if not ok:
        warnings.warn(f"measure: quadrature did not converge to {CONVERGED:g} within {MAX_NODES} "
                      f"nodes per direction; returning the finest estimate", RuntimeWarning, stacklevel=3)
    return total


def _check_surface(surface) -> Surface:
    if not isinstance(surface, Surface):
        raise ValueError(f"surface: expected a parasurf Surface, got {type(surface).__name__}")
    return surface


def area(surface: Surface, n=None) -> float:
    """Surface area A = ∬ |Q_u x Q_v| du dv.

    Integrates the length of the normal of Eq. 6-13 by composite Gauss-Legendre quadrature
    (``ORDER`` nodes per panel, panels aligned with knots/vertices; see the module docstring).
    For a ``Revolution`` |Q_t x Q_phi| does not depend on phi, so A = angle ∫ rho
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
    """
    surface = _check_surface(surface)
    n = _panels_arg(n) if n is not None else None
    rev_cls = _revolution_class()
    if rev_cls is not None and isinstance(surface, rev_cls):
        return _revolution_area(surface, n)
    return _integrate(surface, lambda q, d: np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1), n)


def _profile_integral(rev, f, n) -> float:
    """∫ f(t) dt over the profile, panels broken at its knots/vertices and axis touches."""
    lo, hi = rev.profile.domain
    breaks = sorted(set(_curve_breaks(rev.profile)) | set(_axis_touches(rev)))
    fixed = _panels_arg(n)

    def estimate(p: int) -> tuple[float, float]:
        t, w = _rule(lo, hi, breaks, p)
        vals = f(t)
        return float(w @ vals), float(w @ np.abs(vals))

    if fixed is not None:
        return estimate(fixed[0])[0]
    p = 2
    prev, _ = estimate(p)
    while p * ORDER * (len(breaks) + 1) < 64 * MAX_NODES:
        p *= 2
        cur, scale = estimate(p)
        if abs(cur - prev) <= CONVERGED * max(scale, 1e-300):
            return cur
        prev = cur
    warnings.warn("measure: profile quadrature did not converge; returning the finest estimate",
                  RuntimeWarning, stacklevel=4)
    return prev


def _revolution_area(rev, n) -> float:
    """A = angle ∫ rho sqrt(z'^2 + rho'^2) dt (Pappus-Guldin; |Q_t x Q_phi| does not depend on phi).

    Written as sqrt(rho^2 z'^2 + (w . w' - z z')^2) with w = P - a, z = w . d, which stays smooth
    where the profile meets the axis and is right for profiles not coplanar with the axis too.
    """
    a = np.asarray(rev.axis_point, dtype=float)
    d = np.asarray(rev.axis_direction, dtype=float)
    d = d / np.linalg.norm(d)

    def f(t):
        w = rev.profile.evaluate(t) - a
        dw = rev.profile.derivative(t, 1)
        z, dz = w @ d, dw @ d
        rho2 = np.maximum(np.einsum("...i,...i->...", w, w) - z * z, 0.0)
        return np.sqrt(rho2 * dz * dz + (np.einsum("...i,...i->...", w, dw) - z * dz) ** 2)

    return float(rev.angle) * _profile_integral(rev, f, n)


# -- closedness --------------------------------------------------------------
def _revolution_class():
    from .surfaces import revolution as _rev
    return getattr(_rev, "Revolution", None)


def _size(points: np.ndarray) -> float:
    pts = points.reshape(-1, 3)
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


def _axial_radial(rev, t: np.ndarray):
    """Axial z(t), squared radius rho(t)^2 and z'(t) of a revolution's profile about its axis."""
    a = np.asarray(rev.axis_point, dtype=float)
    d = np.asarray(rev.axis_direction, dtype=float)
    d = d / np.linalg.norm(d)
    p = rev.profile.evaluate(t) - a
    z = p @ d
    rho2 = np.maximum(np.einsum("...i,...i->...", p, p) - z * z, 0.0)
    dz = rev.profile.derivative(t, 1) @ d
    return z, rho2, dz


def _axis_touches(rev, n: int = 1025, iterations: int = 60) -> list[float]:
    """Interior profile parameters where the profile meets the axis (rho = 0).

    Found as the zeros of d(rho^2)/dt = 2 (w . w' - z z') bracketed on ``n`` samples and
    refined by bisection, kept where rho <= 1e-9 of the profile size.
    """
    lo, hi = rev.profile.domain
    t = np.linspace(lo, hi, n)
    a = np.asarray(rev.axis_point, dtype=float)
    d = np.asarray(rev.axis_direction, dtype=float)
    d = d / np.linalg.norm(d)

    def g(tt):
        w = rev.profile.evaluate(tt) - a
        dw = rev.profile.derivative(tt, 1)
        return np.einsum("...i,...i->...", w, dw) - (w @ d) * (dw @ d)

    gt = g(t)
    idx = np.nonzero((gt[:-1] < 0) & (gt[1:] >= 0))[0]       # minima of rho^2
    if idx.size == 0:
        return []
    left, right = t[idx], t[idx + 1]
    for _ in range(iterations):
        mid = 0.5 * (left + right)
        neg = g(mid) < 0
        left, right = np.where(neg, mid, left), np.where(neg, right, mid)
    roots = 0.5 * (left + right)
    _, rho2, _ = _axial_radial(rev, roots)
    tol = _CLOSED_TOL * max(_size(rev.profile.evaluate(t)), 1e-300)
    return [float(x) for x in roots[np.sqrt(rho2) <= tol]]


def _is_full_turn(rev) -> bool:
    return abs(float(rev.angle) - 2 * math.pi) <= 1e-12 * 2 * math.pi


def _revolution_closed(rev) -> bool:
    if not _is_full_turn(rev):
        return False
    lo, hi = rev.profile.domain
    ts = np.linspace(lo, hi, _CLOSED_SAMPLES)
    pts = rev.profile.evaluate(ts)
    tol = _CLOSED_TOL * max(_size(pts), 1e-300)
    if np.linalg.norm(pts[0] - pts[-1]) <= tol:
        return True
    _, rho2, _ = _axial_radial(rev, np.array([lo, hi]))
    return bool(np.all(np.sqrt(rho2) <= tol))


def _edges_close(e0: np.ndarray, e1: np.ndarray, tol: float) -> bool:
    """True when opposite boundary edges e0, e1 (k, 3) make the surface closed in that direction."""
    def same(a, b):
        return bool(np.max(np.linalg.norm(a - b, axis=-1)) <= tol)

    def point(a):
        return bool(np.max(np.linalg.norm(a - a.mean(axis=0), axis=-1)) <= tol)

    return (same(e0, e1) or same(e0, e1[::-1]) or (point(e0) and point(e1))
            or (same(e0, e0[::-1]) and same(e1, e1[::-1])))


def is_closed(surface: Surface) -> bool:
    """Whether ``surface`` bounds a volume (see the module docstring for the rules).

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
    rev_cls = _revolution_class()
    if rev_cls is not None and isinstance(surface, rev_cls):
        return _revolution_closed(surface)
    (u0, u1), (v0, v1) = surface.domain
    us = np.linspace(u0, u1, _CLOSED_SAMPLES)
    vs = np.linspace(v0, v1, _CLOSED_SAMPLES)
    q = surface.grid(us, vs)
    tol = _CLOSED_TOL * max(_size(q), 1e-300)
    return _edges_close(q[0], q[-1], tol) and _edges_close(q[:, 0], q[:, -1], tol)


# -- volume ------------------------------------------------------------------
def _revolution_volume(rev, n) -> float:
    """V = pi |∫ rho^2 z' dt| (the disc integral; Pappus for closed profiles)."""
    def f(t):
        _, rho2, dz = _axial_radial(rev, t)
        return rho2 * dz
    return abs(math.pi * _profile_integral(rev, f, n))


def volume(surface: Surface, n=None) -> float | None:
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
    rev_cls = _revolution_class()
    if rev_cls is not None and isinstance(surface, rev_cls):
        return _revolution_volume(surface, n)
    (u0, u1), (v0, v1) = surface.domain
    centre = surface.grid(np.linspace(u0, u1, 9), np.linspace(v0, v1, 9)).reshape(-1, 3).mean(axis=0)
    vol = _integrate(surface, lambda q, d: np.einsum("...i,...i->...", q - centre, np.cross(d.Qu, d.Qv)) / 3.0, n)
    return abs(vol)
