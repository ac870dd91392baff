"""B-splines fitted to analytic curves and surfaces, refined only where their measured error is.

Used only where the kernel has no exact form that reproduces the analytic parametrisation
(the sweep direction of sweeps, ruled pieces between curves whose rational forms differ,
offset sheets and offset profiles of thickened parts, surfaces without a builder). Every fit
interpolates the analytic function at its own parameters (scipy ``make_interp_spline``,
not-a-knot), so the B-spline's parameter *is* the analytic one and the parametric deviation
|Q - S| -- an upper bound of the distance between the two -- is measured directly: at the
quarter points of every interval between nodes, where interpolation errs most, then once more
at the eighth points before the fit is accepted. Intervals whose error exceeds half the
tolerance (or whose normal / slope error exceeds half its bound) are cut, and only those, into
as many parts as the error's ratio to the bound asks for at the interpolant's order of
convergence: a sweep along a path that bends sharply in one place refines there, not
everywhere. Interpolation is quintic (h^6) except along straight directions. Every fit
records its measured deviations, its node count and the time it took.
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import cast

import numpy as np
from OCP.Geom import Geom_BSplineSurface

from ..analytic import basis
from ..errors import KernelError
from ..kernel import convert, guard

__all__ = ["CurveFit", "Fit", "fit_curves", "fit_grid", "fit_patch", "MARGIN", "DEGREE"]

#: a fit aims at this fraction of its tolerance, so that points between the measured ones stay within it
MARGIN = 0.5
#: the degree of the interpolating splines (except along straight directions: 1)
DEGREE = 5
#: the first check points (where cubic interpolation errs most) and the final, staggered ones
_CHECK = (0.25, 0.5, 0.75)
_VERIFY = (0.125, 0.375, 0.625, 0.875)


def _interp(x: np.ndarray, y: np.ndarray, k: int, axis: int):
    """(full knots, coefficients with the interpolated axis first, degree) of the interpolant of y(x)."""
    from scipy.interpolate import make_interp_spline  # only a build that fits needs scipy
    k = min(k, len(x) - 1)
    s = make_interp_spline(x, y, k=k, axis=axis)
    return np.asarray(s.t), np.asarray(s.c), k


def _design(x: np.ndarray, knots: np.ndarray, k: int, nder: int = 0) -> np.ndarray:
    """Basis matrices (nder + 1, len(x), n) of the spline space at x (clipped into its domain)."""
    n = len(knots) - k - 1
    x = np.clip(np.asarray(x, dtype=np.float64), knots[k], knots[n])
    return basis.dense_basis(knots, k, n, x, nder)


def _between(x: np.ndarray, fractions) -> np.ndarray:
    """Points at ``fractions`` of every interval of the sorted nodes x, (len(x) - 1, len(fractions))."""
    return x[:-1, None] + np.diff(x)[:, None] * np.asarray(fractions)[None, :]


#: only intervals whose error is within this factor of the worst are cut in one pass: an
#: interpolant's error rings away from where it is large, and that ringing goes once the worst
#: intervals are resolved, so cutting it at once would refine where the curve is plain
WORST_SHARE = 1e-2
#: at most this many sub-intervals per interval and pass (refinement stays local)
MAX_CUT = 4


def _pieces(ratio: np.ndarray, order: int) -> np.ndarray:
    """Sub-intervals per interval for errors ``ratio`` times their bound, converging as h^order:
    (ratio)^(1/order) of them (at least 2, at most ``MAX_CUT``) where the bound is exceeded and the
    error is within ``WORST_SHARE`` of the worst; 1 elsewhere."""
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.ceil(np.maximum(ratio, 1.0) ** (1.0 / order) * 1.05)
    worst = float(np.max(ratio, initial=0.0))
    return np.where((ratio > 1.0) & (ratio >= WORST_SHARE * worst), np.clip(k, 2, MAX_CUT), 1).astype(int)


def _subdivide(x: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The nodes x with interval i cut into k[i] equal parts."""
    extra = [x[i] + (x[i + 1] - x[i]) * np.arange(1, k[i]) / k[i] for i in np.flatnonzero(k > 1)]
    return np.sort(np.concatenate([x] + extra))


# -- curves (a family of them, sharing one knot vector) --------------------------------------
@dataclass(frozen=True)
class CurveFit:
    """Interpolating B-splines of a family of curves, one knot vector for all.

    Attributes
    ----------
    knots : (n + degree + 1,) ndarray
        Full knot vector in the analytic parameter.
    coefficients : (n, ...) ndarray
        Control points, the fitted family's shape after the first axis.
    degree : int
    deviation : float
        Largest measured |f(x) - S(x)| between the nodes (absolute).
    slope_deviation : float
        Largest measured |f'(x) - S'(x)|, when the slopes were given (else 0).
    nodes : int
    seconds : float
        Time the fit took.
    """

    knots: np.ndarray
    coefficients: np.ndarray
    degree: int
    deviation: float
    slope_deviation: float
    nodes: int
    seconds: float

    def evaluate(self, x, nder: int = 0) -> np.ndarray:
        """S^(nder)(x), (len(x), ...)."""
        m = _design(x, self.knots, self.degree, nder)[nder]
        return np.tensordot(m, self.coefficients, axes=(1, 0))


def _curve_errors(f, x, knots, coef, k, fractions, with_slopes):
    """Per-interval (value error, slope error) of the interpolant at ``fractions`` of each interval."""
    xc = _between(x, fractions)
    values, slopes = f(xc.ravel())
    m = _design(xc.ravel(), knots, k, 1 if with_slopes else 0)

    def worst(a, b):
        d = np.linalg.norm(a - b, axis=-1).reshape((len(xc.ravel()), -1)).max(axis=1)
        return d.reshape(xc.shape).max(axis=1)
    err = worst(values, np.tensordot(m[0], coef, axes=(1, 0)))
    serr = worst(slopes, np.tensordot(m[1], coef, axes=(1, 0))) if with_slopes else np.zeros_like(err)
    return err, serr


def fit_curves(f: Callable, lo: float, hi: float, *, tol: float, slope_tol: float | None = None,
               degree: int = DEGREE, start: int = 9, max_nodes: int = 4097) -> CurveFit:
    """Interpolating B-splines of the curves ``f`` over [lo, hi], within ``tol`` (and ``slope_tol``).

    Parameters
    ----------
    f : callable
        ``f(x)`` for parameters x (m,) returns ``(values, slopes)``: values (m, ..., 3), the
        family of points at x, and their x-derivatives of the same shape (or None).
    lo, hi : float
        A smooth span of the parameter (no kinks inside).
    tol : float
        Bound on |f - S| (absolute); the fit aims at ``MARGIN`` of it.
    slope_tol : float, optional
        Bound on |f' - S'|; needs the slopes.
    degree : int
        1 where f is linear in x (two nodes are exact), else 3 or 5 (the default: quintic
        interpolation converges as h^6, needing far fewer nodes at tight tolerances).

    Returns
    -------
    CurveFit

    Raises
    ------
    KernelError
        ``max_nodes`` reached before the error was within the bounds.
    """
    clock = time.perf_counter()
    x = np.linspace(lo, hi, 2 if degree == 1 else start)
    with_slopes = slope_tol is not None
    verified = False
    while True:
        values, _ = f(x)
        knots, coef, k = _interp(x, values, degree, 0)
        err, serr = _curve_errors(f, x, knots, coef, k, _VERIFY if verified else _CHECK, with_slopes)
        cuts = _pieces(err / (MARGIN * tol), k + 1)
        if with_slopes:
            assert slope_tol is not None  # with_slopes says so
            cuts = np.maximum(cuts, _pieces(serr / (MARGIN * slope_tol), k))
        if not (cuts > 1).any():
            if verified:
                break
            verified = True
            continue
        verified = False
        if len(x) >= max_nodes or degree == 1:
            raise KernelError("fit_curves", f"could not fit within {tol:.3g} (deviation {err.max():.3g} "
                                            f"at {len(x)} nodes)")
        x = _subdivide(x, cuts)
    final, fslope = _curve_errors(f, x, knots, coef, k, _CHECK, with_slopes)
    return CurveFit(knots, coef, k, float(max(err.max(), final.max())), float(max(serr.max(), fslope.max())),
                    len(x), time.perf_counter() - clock)


# -- surfaces ----------------------------------------------------------------------------------
@dataclass
class Fit:
    """A fitted B-spline surface, its measured deviations, the nodes per direction and its time.

    ``geom`` is the ``Geom_BSplineSurface`` (U, V = the analytic u, v); ``angle`` is the largest
    measured angle between its normal and the analytic one (radians; 0 when not measured); ``mean``
    the mean signed normal deviation |integral of (S - Q) . n dA| / area (what the patch moves a
    volume by, per unit area; 0 when not measured).
    """

    geom: Geom_BSplineSurface
    deviation: float
    samples: tuple[int, int]
    angle: float = 0.0
    seconds: float = 0.0
    mean: float = 0.0


@dataclass(frozen=True)
class _Grid:
    """The current nodes and check points of a 2-D fit, and the interpolant on them."""

    us: np.ndarray
    vs: np.ndarray
    tu: np.ndarray
    tv: np.ndarray
    ku: int
    kv: int
    coef: np.ndarray

    @classmethod
    def interpolate(cls, points, us, vs, degree_u, degree_v):
        tu, c1, ku = _interp(us, points(us, vs), degree_u, 0)
        tv, c2, kv = _interp(vs, c1, degree_v, 1)
        return cls(us, vs, tu, tv, ku, kv, np.swapaxes(c2, 0, 1))  # c2 has the v axis first

    def values(self, um, vm, nder: int = 0):
        bu, bv = _design(um, self.tu, self.ku, nder), _design(vm, self.tv, self.kv, nder)

        def tensor(mu, mv):  # sum_ij mu_ai mv_bj c_ij, contracted one direction at a time
            return np.tensordot(np.tensordot(mu, self.coef, axes=(1, 0)), mv, axes=(1, 1)).swapaxes(1, 2)
        s = tensor(bu[0], bv[0])
        if not nder:
            return s, None
        return s, (tensor(bu[1], bv[0]), tensor(bu[0], bv[1]))

    def geom(self):
        uk, um = convert.knots_and_mults(self.tu)
        vk, vm = convert.knots_and_mults(self.tv)
        with guard.kernel("Geom_BSplineSurface"):
            return Geom_BSplineSurface(convert.array2_pnt(self.coef), convert.array1_real(uk), convert.array1_real(vk),
                                       convert.array1_int(um), convert.array1_int(vm), self.ku, self.kv)


def _ratios(err: np.ndarray, um, vm, grid: _Grid, bound: float):
    """Per u and v interval, the largest error (times 1 / bound) between its nodes: on the v node
    lines between u nodes and vice versa; a cell over the bound in neither gives its error to both."""
    on_u, on_v = np.isin(um, grid.us), np.isin(vm, grid.vs)
    iu = np.clip(np.searchsorted(grid.us, um, side="right") - 1, 0, len(grid.us) - 2)
    iv = np.clip(np.searchsorted(grid.vs, vm, side="right") - 1, 0, len(grid.vs) - 2)
    r = err / bound
    ratio_u = np.zeros(len(grid.us) - 1)
    ratio_v = np.zeros(len(grid.vs) - 1)
    np.maximum.at(ratio_u, iu[~on_u], r[~on_u][:, on_v].max(axis=1))
    np.maximum.at(ratio_v, iv[~on_v], r[on_u][:, ~on_v].max(axis=0))
    rows, cols = np.nonzero(r > 1.0)
    lone = (ratio_u[iu[rows]] <= 1.0) & (ratio_v[iv[cols]] <= 1.0)
    np.maximum.at(ratio_u, iu[rows[lone]], r[rows[lone], cols[lone]])
    np.maximum.at(ratio_v, iv[cols[lone]], r[rows[lone], cols[lone]])
    return ratio_u, ratio_v


@dataclass(frozen=True)
class _Errors:
    """The measured errors of a 2-D fit on its check grid um x vm: distances, normal angles and the
    tilts of the fitted u- and v-tangents out of the true tangent plane (|S_u . n| / |S_u|: the
    normal's error in each direction, each caused by that direction's interpolation; or None),
    and the mean signed normal deviation (None unless asked for, on the quarter points)."""

    um: np.ndarray
    vm: np.ndarray
    err: np.ndarray
    angle: np.ndarray | None
    tilts: tuple | None
    mean: float | None


def _boole(x: np.ndarray) -> np.ndarray:
    """Weights of Boole's rule on the nodes x and the quarter points between them (4 len(x) - 3 points)."""
    w = np.zeros(4 * len(x) - 3)
    for i, h in enumerate(np.diff(x)):
        w[4 * i:4 * i + 5] += h / 90.0 * np.array([7.0, 32.0, 12.0, 32.0, 7.0])
    return w


def _surface_errors(points, normals, grid: _Grid, fractions, with_mean: bool) -> _Errors:
    """The errors at the nodes and ``fractions`` of every interval (the mean only on the quarter points)."""
    um = np.unique(np.r_[grid.us, _between(grid.us, fractions).ravel()])
    vm = np.unique(np.r_[grid.vs, _between(grid.vs, fractions).ravel()])
    s, tangents = grid.values(um, vm, 1 if normals is not None else 0)
    diff = points(um, vm) - s
    err = np.linalg.norm(diff, axis=-1)
    if normals is None:
        return _Errors(um, vm, err, None, None, None)
    n = normals(um, vm)
    big = np.cross(*tangents)
    da = np.linalg.norm(big, axis=-1)
    n_fit = big / np.maximum(da[..., None], 1e-300)
    angle = np.nan_to_num(np.arctan2(np.linalg.norm(np.cross(n, n_fit), axis=-1),
                                     np.einsum("...i,...i->...", n, n_fit)), nan=0.0)
    tilts = tuple(np.nan_to_num(np.abs(np.einsum("...i,...i->...", d, n))
                                / np.maximum(np.linalg.norm(d, axis=-1), 1e-300), nan=0.0) for d in tangents)
    mean = None
    if with_mean and fractions == _CHECK:
        wu, wv = _boole(grid.us), _boole(grid.vs)
        flux = wu @ (np.einsum("...i,...i->...", diff, n_fit) * da) @ wv
        mean = abs(float(flux)) / max(float(wu @ da @ wv), 1e-300)
    return _Errors(um, vm, err, angle, tilts, mean)


def _tilt_ratios(tilt: np.ndarray, coords: np.ndarray, nodes: np.ndarray, axis: int, bound: float) -> np.ndarray:
    """Per interval of ``nodes`` along ``axis``, the largest tangent tilt there (times 1 / bound)."""
    i = np.clip(np.searchsorted(nodes, coords, side="right") - 1, 0, len(nodes) - 2)
    out = np.zeros(len(nodes) - 1)
    np.maximum.at(out, i, tilt.max(axis=1 - axis) / bound)
    return out


def _cuts(e: _Errors, grid: _Grid, tol: float, angle_tol: float | None):
    """Sub-intervals per u and v interval from the distance errors (order degree + 1) and the
    tangents' tilts (order degree), each direction's from its own tangent."""
    ru, rv = _ratios(e.err, e.um, e.vm, grid, MARGIN * tol)
    cut_u, cut_v = _pieces(ru, grid.ku + 1), _pieces(rv, grid.kv + 1)
    if angle_tol and e.tilts is not None:
        au = _tilt_ratios(e.tilts[0], e.um, grid.us, 0, MARGIN * angle_tol / 2 ** 0.5)
        av = _tilt_ratios(e.tilts[1], e.vm, grid.vs, 1, MARGIN * angle_tol / 2 ** 0.5)
        cut_u, cut_v = np.maximum(cut_u, _pieces(au, grid.ku)), np.maximum(cut_v, _pieces(av, grid.kv))
    return cut_u, cut_v


def _meets(points: Callable, normals: Callable | None, grid, tol: float, angle_tol: float | None) -> bool:
    """Whether the fit meets ``tol`` (and ``angle_tol``) at the dense verification samples."""
    e = _surface_errors(points, normals, grid, _VERIFY, False)
    return bool(e.err.max() <= tol and (e.angle is None or angle_tol is None or e.angle.max() <= angle_tol))


def fit_grid(points: Callable, u_range: tuple[float, float], v_range: tuple[float, float], *,
             degree_u: int = DEGREE, degree_v: int = DEGREE, tol: float,
             normals: Callable | None = None, angle_tol: float | None = None, mean_tol: float | None = None,
             start=(9, 9), max_samples: int = 1025) -> Fit:
    """Interpolating B-spline surface of ``points(us, vs) -> (nu, nv, 3)`` over the rectangle within ``tol``.

    Parameters
    ----------
    points : callable
        The analytic points on a tensor grid of parameters (1-D arrays).
    u_range, v_range : (float, float)
        A smooth patch of the domain (no kinks inside).
    degree_u, degree_v : int
        1 where the surface is linear in that parameter (two nodes are exact), else 3 or 5 (the default).
    tol : float
        Bound on the parametric deviation (absolute); the fit aims at ``MARGIN`` of it.
    normals, angle_tol : callable and float, optional
        ``normals(us, vs) -> (nu, nv, 3)`` unit normals, and the bound (radians) on the angle
        between them and the fitted surface's (undefined normals, NaN, are skipped).
    mean_tol : float, optional
        Bound on the mean signed normal deviation (Boole's rule over the quarter points): what the
        patch moves an enclosed volume by, per unit area. While it is exceeded the distance bound
        is halved below the largest error, so the fit refines where its error is largest.
    """
    clock = time.perf_counter()
    us = np.linspace(*u_range, 2 if degree_u == 1 else start[0])
    vs = np.linspace(*v_range, 2 if degree_v == 1 else start[1])
    normals = normals if (angle_tol or mean_tol) else None
    bound, verified, mean = tol, False, 0.0
    while True:
        grid = _Grid.interpolate(points, us, vs, degree_u, degree_v)
        e = _surface_errors(points, normals, grid, _VERIFY if verified else _CHECK, mean_tol is not None)
        if e.mean is not None:
            assert mean_tol is not None  # a mean is measured only when asked for
            mean = e.mean
            if mean > MARGIN * mean_tol:
                bound = min(bound, 0.5 * float(e.err.max()) / MARGIN)
        cut_u, cut_v = _cuts(e, grid, bound, angle_tol)
        cut_u[:] = 1 if degree_u == 1 else cut_u
        cut_v[:] = 1 if degree_v == 1 else cut_v
        if not ((cut_u > 1).any() or (cut_v > 1).any()):
            if verified:
                break
            verified = True
            continue
        verified = False
        if len(us) + (cut_u - 1).sum() > max_samples or len(vs) + (cut_v - 1).sum() > max_samples:
            if bound < tol and _meets(points, normals, grid, tol, angle_tol):
                # the cap stops the chase of mean_tol (the bound halved below tol), but the fit meets
                # tol and angle_tol themselves; its mean deviation is returned for the volume check
                e = _surface_errors(points, normals, grid, _VERIFY, mean_tol is not None)
                mean = e.mean if e.mean is not None else mean
                break
            raise KernelError("fit_patch", f"could not fit within {tol:.3g} (deviation {e.err.max():.3g} at "
                                           f"{len(us)} x {len(vs)} samples)")
        us, vs = _subdivide(us, cut_u), _subdivide(vs, cut_v)
    first = _surface_errors(points, normals, grid, _CHECK, False)  # angles whenever e has them (same normals)
    worst_angle = 0.0 if e.angle is None else float(max(e.angle.max(), cast(np.ndarray, first.angle).max()))
    return Fit(grid.geom(), float(max(e.err.max(), first.err.max())), (len(us), len(vs)), worst_angle,
               time.perf_counter() - clock, mean)


def surface_points(surface) -> Callable:
    """``points(us, vs)`` of an analytic surface (its tensor grid)."""
    return surface.grid


def surface_normals(surface) -> Callable:
    """``normals(us, vs)``: unit normals Q_u x Q_v (Eq. 6-13) of an analytic surface on a tensor grid."""
    def normals(us, vs):
        d = surface.grid_derivatives(us, vs)
        n = np.cross(d.Qu, d.Qv)
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.nan)
    return normals


def fit_patch(surface, u_range, v_range, *, degree_u: int = DEGREE, degree_v: int = DEGREE, tol: float,
              angle_tol: float | None = None, mean_tol: float | None = None, start=(9, 9),
              max_samples: int = 1025) -> Fit:
    """:func:`fit_grid` of an analytic surface over ``u_range x v_range`` (its own points and normals)."""
    return fit_grid(surface_points(surface), u_range, v_range, degree_u=degree_u, degree_v=degree_v, tol=tol,
                    normals=surface_normals(surface), angle_tol=angle_tol, mean_tol=mean_tol, start=start,
                    max_samples=max_samples)
