"""Profiles as smooth pieces of (rational) B-splines, and the offsets of those pieces.

A sweep [P(t) 1][T(s)] (Eq. 6-15, 6-16) is affine in the profile point, so a profile in
exact B-spline form, P(t) = sum R_i(U) P_i, sweeps to sum R_i(U) [P_i 1][T(s)]: the surface
is that B-spline in U times the curves D_i(s) = [P_i 1][T(s)] of its poles, exactly. Only
the pole curves need fitting, in s alone (:mod:`.sweeps`). The same pieces carry the offset
profiles of thickened revolutions and sweeps (:mod:`.walls`): a line's offset is the line
moved (exact), a circle's the concentric circle (exact), anything else an interpolating
B-spline fitted to the analytic offset points within a recorded deviation.

Pieces are split where the profile's first derivative jumps (a polygon's corners, a spline's
C0 knots): one face per smooth piece. A closed smooth profile is split in two, since a face
closing on itself has two coincident boundary edges (which Boolean checks read as
self-interference and STEP readers mishandle).
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from ..analytic.base import Curve
from . import curves, fit

__all__ = ["ProfilePiece", "c1_breaks", "spline_pieces", "moved_piece", "fitted_piece", "spline_points"]


def c1_breaks(curve: Curve) -> np.ndarray:
    """Interior breakpoints t where the first derivative P'(t) jumps (corners, C0 knots), sorted."""
    bp = np.asarray(curve.breakpoints(), dtype=np.float64)
    if bp.size == 0:
        return bp
    lo, hi = curve.domain
    eps = 1e-9 * (hi - lo)
    left = curve.derivative(np.maximum(bp - eps, lo))
    right = curve.derivative(np.minimum(bp + eps, hi))
    scale = np.maximum(np.linalg.norm(left, axis=-1), np.linalg.norm(right, axis=-1))
    return bp[np.linalg.norm(left - right, axis=-1) > 1e-6 * scale]


@dataclass(frozen=True)
class ProfilePiece:
    """One smooth piece of a profile: the B-spline ``spline`` over its kernel parameter range ``u``.

    Attributes
    ----------
    spline : curves.Spline
        Poles (n, 3), weights or None, knots, degree; several pieces may share one.
    u : (float, float)
        The piece's range of the spline parameter U.
    t : (float, float)
        The piece's range of the analytic parameter t.
    identity : bool
        U is t itself on this piece.
    deviation : float
        Measured distance from the analytic curve it stands for (0 for exact forms).
    """

    spline: curves.Spline
    u: tuple[float, float]
    t: tuple[float, float]
    identity: bool
    deviation: float = 0.0

    def geom(self):
        return self.spline.geom()


def spline_pieces(curve: Curve, size: float) -> list[ProfilePiece] | None:
    """The smooth pieces of ``curve`` in exact (rational) B-spline form, or None when it has none.

    Polynomial forms keep the analytic parameter (U = t) and split at :func:`c1_breaks`; an
    ellipse arc is rational in another parameter (``curves.rational_spline``) and has no
    breaks. A closed curve without breaks is split at the middle of its range.
    """
    found = curves.rational_spline(curve)
    if found is None:
        return None
    spl, tag = found
    own = tag == ("own",)
    (t0, t1), (u0, u1) = curve.domain, spl.domain
    cuts = c1_breaks(curve) if own else np.empty(0)
    if cuts.size == 0 and curves.is_closed(curve, 1e-9 * size):
        cuts = np.array([0.5 * (t0 + t1)])
    ts = np.r_[t0, cuts, t1]
    # U = t for polynomial forms; the ellipse's arcs are of equal angle, so its mid-range U is its mid-range t
    us = ts if own else u0 + (ts - t0) * (u1 - u0) / (t1 - t0)
    return [ProfilePiece(spl, (float(us[i]), float(us[i + 1])), (float(ts[i]), float(ts[i + 1])), own)
            for i in range(len(ts) - 1)]


def spline_points(spl: curves.Spline, u: np.ndarray) -> np.ndarray:
    """Points (len(u), 3) of a (rational) spline at its parameters u (numpy, exact)."""
    from ..analytic import basis
    n = len(spl.poles)
    lo, hi = spl.domain
    m = basis.dense_basis(spl.knots, spl.degree, n, np.clip(u, lo, hi), 0)[0]
    if spl.weights is None:
        return m @ spl.poles
    h = m * spl.weights[None, :]
    return (h @ spl.poles) / h.sum(axis=1, keepdims=True)


def moved_piece(piece: ProfilePiece, target: Callable, curve: Curve, tol: float) -> ProfilePiece | None:
    """The piece's spline moved exactly onto the curve ``target(t)`` when a translation or a
    homothety about a circle's centre does it (a line's offset, a circle's), else None.

    Verified at 33 analytic parameters: target(t) = P(t) + d, or c + f (P(t) - c). The spline is
    an exact form of P, so the moved spline at U is target(t) at the t of the point P(t) = S(U)
    (for a circle, the same angle), whatever the map between U and t.
    """
    t = np.linspace(*piece.t, 33)
    p, q = curve.evaluate(t), target(t)[0]
    shift = q[16] - p[16]
    if np.max(np.linalg.norm(q - p - shift, axis=-1)) <= tol:
        moved = replace(piece.spline, poles=piece.spline.poles + shift)
        return ProfilePiece(moved, piece.u, piece.t, piece.identity)
    centre = _circle_centre(p)
    if centre is None:
        return None
    a, b = np.linalg.norm(p - centre, axis=-1), np.linalg.norm(q - centre, axis=-1)
    if np.ptp(a) > tol or np.ptp(b) > tol or not b[0] > tol:
        return None
    factor = float(b.mean() / a.mean())
    if np.max(np.linalg.norm(centre + (p - centre) * factor - q, axis=-1)) > tol:
        return None
    moved = replace(piece.spline, poles=centre + (piece.spline.poles - centre) * factor)
    return ProfilePiece(moved, piece.u, piece.t, piece.identity)


def _circle_centre(p: np.ndarray) -> np.ndarray | None:
    """Circumcentre of the first, middle and last of the points (n, 3), or None when they are collinear."""
    a, b, c = p[0], p[len(p) // 2], p[-1]
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    nn = float(n @ n)
    if not nn > 1e-24 * float(ab @ ab) * float(ac @ ac):
        return None
    return a + (np.cross(n, ab) * float(ac @ ac) + np.cross(ac, n) * float(ab @ ab)) / (2.0 * nn)


def fitted_piece(piece: ProfilePiece, target: Callable, tol: float, slope_tol: float | None = None) -> tuple:
    """An interpolating cubic B-spline of ``target(t) -> (points, slopes)`` over the piece's t-range.

    Returns (ProfilePiece with U = t, the fit): the deviation it records is measured between
    the nodes (:func:`parasurf.brep.fit.fit_curves`).
    """
    done = fit.fit_curves(target, *piece.t, tol=tol, slope_tol=slope_tol)
    spl = curves.Spline(np.asarray(done.coefficients, dtype=np.float64), None, done.knots, done.degree)
    return ProfilePiece(spl, piece.t, piece.t, True, done.deviation), done
