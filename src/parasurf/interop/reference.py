"""The volume a CAD operation's solid should have, from the formulas (numpy only).

A library's revolve, sweep or loft of a closed section returns a solid even when the analytic
surface is open at its two ends (a sweep of a closed profile, a partial revolution): the solid
is capped there with the planar end sections. Its volume follows from the divergence theorem
over the analytic surface and the two caps,

    V = 1/3 | ∬ (Q - c) . (Q_u x Q_v) du dv  +  sign [ (p_1 - c) . A_1  -  (p_0 - c) . A_0 ] |,

with A_i = 1/2 ∮ (γ_i - c) x dγ_i the vector area of the end curve γ_i (closed by its chord when
its ends differ, as a profile ending on the axis is closed by the axis), p_i a point of its
plane, and sign = +1 when the closed direction is u, -1 when it is v (the caps' orientation
induced by the side's boundary, Stokes). Surfaces closed in both directions use
:func:`parasurf.analytic.measure.volume`. Quadrature: composite 16-point Gauss-Legendre on
panels aligned with ``Surface.breakpoints()``, doubled until the figure settles.
"""
from __future__ import annotations

import numpy as np

from ..analytic import measure
from ..analytic.base import Surface

__all__ = ["reference_volume"]

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(16)
#: boundary samples for the closedness and planarity decisions, and their tolerance relative to the size
_EDGE_SAMPLES = 65
_GEOM_TOL = 1e-9
#: relative change of two successive refinements that ends the quadrature
_RTOL = 1e-13
#: a jump across a breakpoint larger than this (relative to the size) is a discontinuity
_JUMP = 1e-5
#: cap on the quadrature points of one estimate (memory stays bounded: ~150 MB at the cap)
_MAX_POINTS = 1 << 20


def _rule(lo: float, hi: float, breaks, per_span: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [lo, hi], ``per_span`` panels between breakpoints."""
    edges = np.unique(np.r_[lo, [b for b in breaks if lo < b < hi], hi])
    cuts = np.concatenate([np.linspace(a, b, per_span + 1)[:-1] for a, b in zip(edges[:-1], edges[1:])] + [[hi]])
    half = 0.5 * np.diff(cuts)[:, None]
    mid = 0.5 * (cuts[:-1] + cuts[1:])[:, None]
    return (mid + half * _NODES).ravel(), (half * _WEIGHTS).ravel()


def _converge(estimate, max_panels: int, panels: int = 2):
    """Double the panels until two estimates (scalars or vectors) agree to ``_RTOL`` of their size."""
    old = estimate(panels)
    while 2 * panels <= max_panels:
        panels *= 2
        new = estimate(panels)
        if np.linalg.norm(new - old) <= _RTOL * max(float(np.linalg.norm(new)), 1e-300):
            return new
        old = new
    return old


def _max_panels(points: int, spans: int) -> int:
    """The most panels per span (a power of two, at least 2) keeping ``spans`` spans within ``points`` nodes."""
    panels = 2
    while 2 * panels * spans * len(_NODES) <= points:
        panels *= 2
    return panels


def _size(points: np.ndarray) -> float:
    pts = points.reshape(-1, 3)
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))


def _closes(e0: np.ndarray, e1: np.ndarray, tol: float) -> bool:
    """Opposite boundary edges glue (either way round) or both collapse to points (poles)."""
    def point(a):
        return bool(np.max(np.linalg.norm(a - a.mean(axis=0), axis=-1)) <= tol)
    return bool(np.max(np.linalg.norm(e0 - e1, axis=-1)) <= tol or np.max(np.linalg.norm(e0 - e1[::-1], axis=-1)) <= tol
                or (point(e0) and point(e1)))


def _planar(points: np.ndarray, tol: float) -> bool:
    centred = points - points.mean(axis=0)
    normal = np.linalg.svd(centred, full_matrices=False)[2][-1]
    return bool(np.max(np.abs(centred @ normal)) <= tol)


def _cap_flux(surface: Surface, closed_first: bool, at: float, centre: np.ndarray) -> float:
    """(p - c) . A of the planar end curve where the open parameter equals ``at``."""
    (u0, u1), (v0, v1) = surface.domain
    lo, hi = (u0, u1) if closed_first else (v0, v1)
    breaks = surface.breakpoints()[0 if closed_first else 1]

    def estimate(panels):
        t, w = _rule(lo, hi, breaks, panels)
        other = np.full_like(t, at)
        d = surface.derivatives(t, other) if closed_first else surface.derivatives(other, t)
        q = surface.evaluate(t, other) if closed_first else surface.evaluate(other, t)
        tangent = d.Qu if closed_first else d.Qv
        return 0.5 * (w @ np.cross(q - centre, tangent))

    area_vector = _converge(estimate, _max_panels(_MAX_POINTS, len(breaks) + 1))
    ends = surface.evaluate(np.array([lo, hi]), np.full(2, at)) if closed_first else \
        surface.evaluate(np.full(2, at), np.array([lo, hi]))
    area_vector = area_vector + 0.5 * np.cross(ends[1] - centre, ends[0] - centre)   # the closing chord
    samples = surface.grid(np.linspace(lo, hi, _EDGE_SAMPLES), np.array([at])) if closed_first else \
        surface.grid(np.array([at]), np.linspace(lo, hi, _EDGE_SAMPLES))
    return float((samples.reshape(-1, 3).mean(axis=0) - centre) @ area_vector)


def _side_flux(surface: Surface, centre: np.ndarray) -> float:
    """∬ (Q - c) . (Q_u x Q_v) du dv over the domain."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = surface.breakpoints()

    def estimate(panels):
        us, wu = _rule(u0, u1, bu, panels)
        vs, wv = _rule(v0, v1, bv, panels)
        q = surface.grid(us, vs)
        d = surface.grid_derivatives(us, vs)
        f = np.einsum("ijk,ijk->ij", q - centre, np.cross(d.Qu, d.Qv))
        return np.array(wu @ f @ wv)

    spans = (len([b for b in bu if u0 < b < u1]) + 1) * (len([b for b in bv if v0 < b < v1]) + 1)
    return float(_converge(estimate, _max_panels(int(np.sqrt(_MAX_POINTS / spans)), 1)))


def _continuous(surface: Surface, size: float) -> bool:
    """No jump across an interior breakpoint, where a path sweep turns its section at a polyline
    corner (the surface then bounds no solid: the corner's wedge is missing)."""
    (u0, u1), (v0, v1) = surface.domain
    bu, bv = surface.breakpoints()
    us, vs = np.linspace(u0, u1, _EDGE_SAMPLES), np.linspace(v0, v1, _EDGE_SAMPLES)
    for b in (x for x in bu if u0 < x < u1):
        side = surface.grid(np.array([b - 1e-7 * (u1 - u0), b + 1e-7 * (u1 - u0)]), vs)
        if np.max(np.linalg.norm(side[0] - side[1], axis=-1)) > _JUMP * size:
            return False
    for b in (x for x in bv if v0 < x < v1):
        side = surface.grid(us, np.array([b - 1e-7 * (v1 - v0), b + 1e-7 * (v1 - v0)]))
        if np.max(np.linalg.norm(side[:, 0] - side[:, 1], axis=-1)) > _JUMP * size:
            return False
    return True


def reference_volume(surface: Surface) -> float | None:
    """Volume of the solid a CAD operation should give for ``surface``, or None when there is none.

    A surface closed in both directions: :func:`parasurf.analytic.measure.volume`. Closed in one
    direction (glued edges or poles) with planar end curves in the other: the capped volume of
    the module docstring (Ex. 6-6's bar, a partial revolution of a closed profile, a ruled loft
    between closed planar sections) -- provided the surface does not jump across a breakpoint.
    Otherwise None.

    Parameters
    ----------
    surface : Surface

    Returns
    -------
    float or None

    Examples
    --------
    >>> import numpy as np, parasurf as ps
    >>> from parasurf.interop.reference import reference_volume
    >>> square = ps.Polyline([[0, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]], closed=True)
    >>> round(reference_volume(ps.Revolution(square, angle=1.0)), 12)    # Pappus: 1 x 1.5 x 1
    1.5
    """
    closed = measure.volume(surface)
    if closed is not None:
        return closed
    (u0, u1), (v0, v1) = surface.domain
    us, vs = np.linspace(u0, u1, _EDGE_SAMPLES), np.linspace(v0, v1, _EDGE_SAMPLES)
    grid = surface.grid(us, vs)
    tol = _GEOM_TOL * _size(grid)
    glued_u = _closes(grid[0], grid[-1], tol)        # edges u = u0 and u = u1 coincide: closed in u
    glued_v = _closes(grid[:, 0], grid[:, -1], tol)  # edges v = v0 and v = v1 coincide: closed in v
    if glued_u == glued_v:
        return None
    closed_first = glued_u
    ends = (grid[:, 0], grid[:, -1]) if closed_first else (grid[0], grid[-1])
    if not all(_planar(e, tol) for e in ends) or not _continuous(surface, _size(grid)):
        return None
    centre = grid.reshape(-1, 3).mean(axis=0)
    lo, hi = (v0, v1) if closed_first else (u0, u1)
    sign = 1.0 if closed_first else -1.0
    flux = _side_flux(surface, centre) + sign * (_cap_flux(surface, closed_first, hi, centre)
                                                 - _cap_flux(surface, closed_first, lo, centre))
    return abs(flux) / 3.0
