"""Sweep surfaces, Eq. 6-14 to 6-16 of the text, and profile-along-path sweeps (Ex. 6-6).

A sweep carries a profile curve P(t) through a one-parameter family of 4x4 transformations
(row-vector convention): Q(t, s) = [P(t) 1] [T(s)] (Eq. 6-15, 6-16). Q_t, Q_tt come from the
profile's exact derivatives; dT/ds and d2T/ds2 from ``transform_derivative`` when given, else the
complex step and hyper-dual numbers where they pass through the transform, else Ridders'
differences with a recorded error bound (:class:`~parasurf.analytic._autodiff.ParameterFunction`).
The transform may be vectorized or written for one s with ``math``.

:class:`PathSweep` carries a planar profile along a path curve with its normal kept on the path
tangent (``"tangent"``, ``"frenet"`` or rotation-minimizing ``"rmf"`` frames), derivatives exact
where the path's are. Frames, exactness per derivative and measured accuracies:
``docs/analytic.md`` (section "Sweeps").
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _validate as V
from .._autodiff import (
    DerivativeMethod,
    Jet,
    ParameterFunction,
    complex_step,
    five_point,
    jet_cross,
    jet_dot,
    jet_stack_rows,
    jet_unit,
)
from .._types import FloatArray
from ..base import Curve, Derivatives, Surface

__all__ = ["Sweep", "PathSweep"]

_PROBE = 5          # probe values of s at construction (not 4: a (4, 4) result must not look entrywise)


def _minrot_matrix(a: FloatArray | Jet, b: Jet) -> Jet:
    """Row-vector matrix (jet) of the minimal rotation taking unit ``a`` onto unit ``b``.

    Column form R = c I + [v]x + v v^T / (1 + c), v = a x b, c = a . b (Rodrigues); the
    row-vector matrix is its transpose, c I - [v]x + v v^T / (1 + c).
    """
    aj = a if isinstance(a, Jet) else Jet.const(np.broadcast_to(a, b.v.shape))
    v = jet_cross(aj, b)
    c = jet_dot(aj, b)
    w = (c + 1.0).recip()
    outer = v.expand(-1) * v.expand(-2) * w.expand(-1).expand(-1)
    c_eye = c.expand(-1).expand(-1) * np.eye(3)
    z = Jet.const(np.zeros_like(v.v[..., 0]))
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    rows = [[z, vz, -vy], [-vz, z, vx], [vy, -vx, z]]
    skew = Jet(*(np.stack([np.stack([e.parts()[k] for e in row], axis=-1) for row in rows], axis=-2)
                 for k in range(3)))
    # x @ skew = v x x, the [v]x term of the column form
    return c_eye + skew + outer


def _path_derivatives(path: Curve, s: FloatArray, upto: int) -> list[FloatArray]:
    """[C, C', ..., C^(upto)] at s (validated, inside the domain); see docs/analytic.md on exactness."""
    out = [path._evaluate(s)]
    kmax = path.max_derivative
    for n in range(1, min(upto, kmax) + 1):
        out.append(path._derivative(s, n))
    if upto <= kmax:
        return out
    lo, hi = path.domain

    def top(x: FloatArray) -> FloatArray:
        return path._derivative(x, kmax) if kmax > 0 else path._evaluate(x)

    # one order above the path's exact ones: complex step on its highest derivative
    nxt = complex_step(top, s, (3,))
    if nxt is None:
        out.extend(five_point(top, s, lo, hi, upto - kmax))
        return out
    out.append(nxt)
    if upto > kmax + 1:
        def stepped(x: FloatArray) -> FloatArray:
            d = complex_step(top, x, (3,))
            assert d is not None
            return d
        out.extend(five_point(stepped, s, lo, hi, upto - kmax - 1))
    return out


def _helical_transform(c: FloatArray, n: FloatArray, pitch: float, turns: float) -> Callable[[Any, int], FloatArray]:
    """d^order T / ds^order of the helical sweep (Ex. 6-4), exact: rotation about (c, n) plus advance."""
    omega = 2.0 * np.pi * turns
    adv = pitch * turns
    kx = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    nn = np.outer(n, n)
    eye = np.eye(3)

    def build(s_in: Any, order: int) -> FloatArray:
        s = np.asarray(s_in, dtype=np.float64)
        th = (omega * s)[..., None, None]
        cth, sth = np.cos(th), np.sin(th)
        if order == 0:
            rcol, tr = cth * eye + sth * kx + (1 - cth) * nn, adv * s
        elif order == 1:
            rcol, tr = omega * (-sth * eye + cth * kx + sth * nn), adv * np.ones_like(s)
        else:
            rcol, tr = omega ** 2 * (-cth * eye - sth * kx + cth * nn), np.zeros_like(s)
        m = np.zeros(s.shape + (4, 4))
        lin = np.swapaxes(rcol, -1, -2)  # row-vector matrix
        m[..., :3, :3] = lin
        # Q = c + R (p - c) + adv s n  ->  translation row c - c @ lin (+ advance)
        base = c if order == 0 else np.zeros(3)
        m[..., 3, :3] = base - np.einsum("i,...ij->...j", c, lin) + tr[..., None] * n
        if order == 0:
            m[..., 3, 3] = 1.0
        return m

    return build


class Sweep(Surface):
    """Sweep surface Q(t, s) = [P(t) 1] [T(s)], Eq. 6-14 to 6-16.

    Parameters
    ----------
    profile : Curve
        The swept entity P(t), t in ``profile.domain``.
    transform : callable
        ``transform(s)`` returning the affine sweep transformations (row-vector convention,
        ``[x y z 1] @ T``): either vectorized, a float array of s (any shape) to shape
        ``s.shape + (4, 4)``, or written for one float s (``math.cos(s)`` ...) returning a
        (4, 4) array or nested list; which one is detected. Stored as :attr:`sweep_transform`
        (the name ``transform`` is the inherited method that moves the surface).
    s_range : (float, float)
        Domain of s; default (0, 1) as in the text.
    transform_derivative : callable, optional
        ``transform_derivative(s, n)`` returning d^n T / ds^n (n = 1, 2), same shape. When
        omitted: complex step (n = 1) and hyper-dual numbers (n = 2) where they pass through the
        transform, else Ridders' differences (see :attr:`derivative_method`).
    require_exact : bool, keyword-only
        Refuse the difference fallback: a derivative the exact methods cannot give raises
        ``ValueError`` (asking for ``transform_derivative``) when it is needed.

    Attributes
    ----------
    profile, sweep_transform, s_range, transform_derivative
    kind : str
        ``"general"``, ``"translation"``, ``"helical"`` or ``"path"`` (:class:`PathSweep`).
    params : dict
        The numbers of a named construction (empty for ``"general"``).
    transform_call : str
        ``"vectorized"`` or ``"elementwise"`` (a transform written for one s).
    derivative_method : (str, str)
        How dT/ds and d2T/ds2 are computed (``"given"`` for the named constructions and
        :class:`PathSweep`, whose frames carry their own derivatives).
    derivative_error : (float, float)
        Bound of the absolute error of the entries of dT/ds and d2T/ds2 (0.0 when exact).

    Examples
    --------
    >>> import math
    >>> from parasurf.analytic.curves import Line
    >>> turn = lambda s: [[math.cos(s), math.sin(s), 0, 0], [-math.sin(s), math.cos(s), 0, 0],
    ...                   [0, 0, 1, 0], [0, 0, 0, 1]]
    >>> sw = Sweep(Line([1, 0, 0], [2, 0, 0]), turn, s_range=(0.0, math.pi))
    >>> sw.transform_call, sw.derivative_method
    ('elementwise', ('richardson', 'richardson'))
    >>> bool(abs(sw.derivatives(0.0, 0.5).Qv[1] - math.cos(0.5)) <= 2 * sw.derivative_error[0])
    True
    """

    param_names = ("t", "s")
    # the numbers of the named constructions (set by translation / helical only)
    vector: FloatArray
    axis_point: FloatArray
    axis_direction: FloatArray
    pitch: float
    turns: float

    def __init__(self, profile: Curve, transform: Callable[[Any], Any], s_range: Any = (0.0, 1.0),
                 transform_derivative: Callable[[FloatArray, int], Any] | None = None, *,
                 require_exact: bool = False) -> None:
        if not isinstance(profile, Curve):
            raise ValueError(f"profile: expected a parasurf Curve, got {type(profile).__name__}")
        if not callable(transform):
            raise ValueError(f"transform: expected a callable s -> (..., 4, 4) array, got {type(transform).__name__}")
        if transform_derivative is not None and not callable(transform_derivative):
            raise ValueError("transform_derivative: expected None or a callable (s, n) -> (..., 4, 4) array, "
                             f"got {type(transform_derivative).__name__}")
        self.profile = profile
        self.sweep_transform = transform
        self.s_range = V.interval("s_range", s_range)
        self.transform_derivative = transform_derivative
        self.kind = "general"
        self.params: dict[str, Any] = {}
        self._function = ParameterFunction(transform, "transform", (4, 4), self.s_range,
                                           np.linspace(*self.s_range, _PROBE), derivative=transform_derivative,
                                           derivative_name="transform_derivative", require_exact=require_exact,
                                           validate=self._check_affine)

    @staticmethod
    def _check_affine(s: FloatArray, m: FloatArray) -> None:
        if not np.allclose(m[..., :, 3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-12):
            bad = int(np.argmax(np.abs(m[..., :, 3] - [0, 0, 0, 1]).max(-1)))
            raise ValueError("transform: expected affine matrices (last column [0, 0, 0, 1], row-vector convention "
                             f"[x y z 1] @ T), got last column {m[bad, :, 3].tolist()} at s = {s[bad]:.17g}")

    # -- how the transform is called and differentiated -----------------------
    @property
    def transform_call(self) -> str:
        """``"vectorized"`` (one call on an array of s) or ``"elementwise"`` (one call per s)."""
        return "elementwise" if self._function.elementwise else "vectorized"

    @property
    def derivative_method(self) -> tuple[DerivativeMethod, DerivativeMethod]:
        """How dT/ds and d2T/ds2 are computed: ``"given"``, ``"complex-step"``, ``"hyper-dual"``,
        ``"richardson"`` (Ridders' differences) or ``"unavailable"`` (``require_exact``)."""
        return self._function.methods[0], self._function.methods[1]

    @property
    def derivative_error(self) -> tuple[float, float]:
        """Largest absolute error estimate of the entries of dT/ds and d2T/ds2 met so far (at the
        construction probe and every evaluation since); 0.0 for the exact methods."""
        return self._function.errors[0], self._function.errors[1]

    # -- named constructors ------------------------------------------------
    @classmethod
    def translation(cls, profile: Curve, vector: Any) -> Sweep:
        """Translational sweep, T(s) = translation by ``s * vector``, s in [0, 1] (Ex. 6-5's [T(s)] with n = |vector|).

        Parameters
        ----------
        profile : Curve
        vector : (3,) array_like
            The sweep displacement; zero is a ``ValueError``.
        """
        vec = V.point("vector", vector)
        if not np.linalg.norm(vec) > 0:
            raise ValueError(f"vector: expected a non-zero translation, got {vec.tolist()}")

        def tr(s_in: Any) -> FloatArray:
            s = np.asarray(s_in, dtype=np.float64)
            m = np.broadcast_to(np.eye(4), s.shape + (4, 4)).copy()
            m[..., 3, :3] = s[..., None] * vec
            out: FloatArray = m
            return out

        def dtr(s_in: Any, n: int) -> FloatArray:
            s = np.asarray(s_in, dtype=np.float64)
            m = np.zeros(s.shape + (4, 4))
            if n == 1:
                m[..., 3, :3] = vec
            return m

        out = cls(profile, tr, (0.0, 1.0), dtr)
        out.kind = "translation"
        out.vector = vec
        out.params = {"vector": vec}
        return out

    @classmethod
    def helical(cls, profile: Curve, axis_point: Any, axis_direction: Any, pitch: float, turns: float) -> Sweep:
        """Helical sweep (Ex. 6-4): right-handed rotation by 2 pi turns s about the axis plus
        an advance of pitch turns s along it, s in [0, 1].

        With axis the x axis, ``pitch = l`` and ``turns = 1`` this is the text's
        [T(s)] = [[1 0 0 0], [0 cos 2 pi s  sin 2 pi s 0], [0 -sin cos 0], [l s 0 0 1]].

        Parameters
        ----------
        profile : Curve
        axis_point : (3,) array_like
        axis_direction : (3,) array_like, non-zero
        pitch : float
            Advance along the axis per turn (any real; 0 gives a surface of revolution).
        turns : float > 0
        """
        c = V.point("axis_point", axis_point)
        n = V.direction("axis_direction", axis_direction)
        pitch = V.scalar("pitch", pitch)
        turns = V.scalar("turns", turns, positive=True)
        build = _helical_transform(c, n, pitch, turns)
        out = cls(profile, lambda s: build(s, 0), (0.0, 1.0), build)
        out.kind = "helical"
        out.axis_point, out.axis_direction, out.pitch, out.turns = c, n, pitch, turns
        out.params = {"axis_point": c, "axis_direction": n, "pitch": pitch, "turns": turns}
        return out

    # -- transform evaluation ----------------------------------------------
    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return (self.profile.domain, self.s_range)

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """The profile's breakpoints in t; none in s (a transform is taken as smooth)."""
        return self.profile.breakpoints(), np.empty(0)

    def transform_at(self, s: Any) -> FloatArray:
        """The sweep transformations T(s), shape ``s.shape + (4, 4)``, however the transform is written.

        Parameters
        ----------
        s : array_like
            Values in ``s_range``.

        Returns
        -------
        ndarray, (..., 4, 4)
        """
        lo, hi = self.s_range
        return self._T(V.parameter(self.param_names[1], s, lo, hi))

    def _T(self, s: FloatArray) -> FloatArray:
        return self._function.value(s)

    def _dT(self, s: FloatArray, n: int) -> FloatArray:
        return self._function.derivative(s, n)

    def _transform_jet(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self._T(s), self._dT(s, 1), self._dT(s, 2)

    # -- surface hooks -----------------------------------------------------
    @staticmethod
    def _apply(p: FloatArray, m: FloatArray, homogeneous: bool) -> FloatArray:
        out: FloatArray = np.einsum("...i,...ij->...j", p, m[..., :3, :3])
        return out + m[..., 3, :3] if homogeneous else out

    def _evaluate(self, t: FloatArray, s: FloatArray) -> FloatArray:
        return self._apply(self.profile._evaluate(t), self._T(s), True)

    def _derivatives(self, t: FloatArray, s: FloatArray) -> Derivatives:
        p = self.profile._evaluate(t)
        p1 = self.profile._derivative(t, 1)
        p2 = self.profile._derivative(t, 2)
        m0, m1, m2 = self._transform_jet(s)
        ap = self._apply
        return Derivatives(ap(p1, m0, False), ap(p, m1, True), ap(p2, m0, False), ap(p1, m1, False), ap(p, m2, True))

    @staticmethod
    def _gapply(p: FloatArray, m: FloatArray, homogeneous: bool) -> FloatArray:
        out: FloatArray = np.einsum("ti,sij->tsj", p, m[:, :3, :3])
        return out + m[None, :, 3, :3] if homogeneous else out

    def _grid(self, ts: FloatArray, ss: FloatArray) -> FloatArray:
        return self._gapply(self.profile._evaluate(ts), self._T(ss), True)

    def _grid_derivatives(self, ts: FloatArray, ss: FloatArray) -> Derivatives:
        p = self.profile._evaluate(ts)
        p1 = self.profile._derivative(ts, 1)
        p2 = self.profile._derivative(ts, 2)
        m0, m1, m2 = self._transform_jet(ss)
        ga = self._gapply
        return Derivatives(ga(p1, m0, False), ga(p, m1, True), ga(p2, m0, False), ga(p1, m1, False), ga(p, m2, True))

    def __repr__(self) -> str:
        return f"Sweep(kind={self.kind!r}, profile={self.profile!r}, s_range={self.s_range})"


class PathSweep(Sweep):
    """Profile carried along a path curve with its plane normal kept on the path tangent (Ex. 6-6).

    Q(t, s) = C(s) + (P(t) - C(s0)) M(s), s in ``path.domain``; M(s) the frame rotation
    (row-vector 3x3) of ``frame`` (see ``docs/analytic.md``).

    Parameters
    ----------
    profile : Curve
        Planar curve lying in the plane through C(s0) with normal C'(s0).
    path : Curve
        The path C(s); its tangent must not vanish.
    frame : {"tangent", "frenet", "rmf"}
    rmf_samples : int, keyword-only
        Table size of the rotation-minimizing frame (>= 3, default 1025).
    tol : float, keyword-only
        Relative tolerance of the planarity / normal / zero-tangent / zero-curvature checks
        (relative to the profile or path size), default 1e-9.

    Attributes
    ----------
    profile, path, frame, kind = "path", params
    """

    def __init__(self, profile: Curve, path: Curve, frame: str = "tangent", *, rmf_samples: int = 1025,
                 tol: float = 1e-9) -> None:
        if not isinstance(profile, Curve):
            raise ValueError(f"profile: expected a parasurf Curve, got {type(profile).__name__}")
        if not isinstance(path, Curve):
            raise ValueError(f"path: expected a parasurf Curve, got {type(path).__name__}")
        if frame not in ("tangent", "frenet", "rmf"):
            raise ValueError(f"frame: expected 'tangent', 'frenet' or 'rmf', got {frame!r}")
        rmf_samples = V.integer("rmf_samples", rmf_samples, minimum=3)
        tol = V.scalar("tol", tol, positive=True)
        self.path = path
        self.frame = frame
        s0, s1 = path.domain
        table = np.linspace(s0, s1, 257)
        c = path._evaluate(table)
        d1 = path._derivative(table, 1)
        size = max(float(np.ptp(c, axis=0).max()), 1e-300)
        speed = np.linalg.norm(d1, axis=-1)
        if np.any(speed <= tol * size / (s1 - s0)):
            k = int(np.argmin(speed))
            raise ValueError(f"path: expected a non-vanishing tangent, got |C'(s)| = {speed[k]:.3g} "
                             f"at s = {table[k]:.17g}")
        self._c0 = c[0].copy()
        self._e0 = d1[0] / speed[0]
        self._check_profile(profile, tol)
        self._check_frame(table, d1, speed, size, tol)
        if frame == "rmf":
            tab = np.linspace(s0, s1, rmf_samples)
            tc, td = path._evaluate(tab), path._derivative(tab, 1)
            self._build_rmf(tab, tc, td / np.linalg.norm(td, axis=-1, keepdims=True))
        super().__init__(profile, self._path_T, (s0, s1), self._path_dT)
        self.kind = "path"
        self.params = {"frame": frame}

    # -- validation ----------------------------------------------------------
    def _check_profile(self, profile: Curve, tol: float) -> None:
        t = np.linspace(*profile.domain, 129)
        p = profile._evaluate(t)
        size = max(float(np.ptp(p, axis=0).max()), float(np.linalg.norm(p[0] - self._c0)), 1e-300)
        centred = p - p.mean(axis=0)
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        if sv[-1] > tol * size * np.sqrt(len(t)) and sv[1] > tol * size:
            dev = float(np.abs(centred @ vt[-1]).max())
            raise ValueError(f"profile: expected a planar curve, got a curve {dev:.3g} away from its best-fit plane")
        dist = (p - self._c0) @ self._e0
        k = int(np.argmax(np.abs(dist)))
        if abs(dist[k]) > tol * size:
            raise ValueError("profile: expected a curve in the plane through the path start point "
                             f"{self._c0.tolist()} normal to the path start tangent {self._e0.tolist()}, got a point "
                             f"{abs(dist[k]):.3g} off that plane at t = {t[k]:.17g}")
        self._profile_size = size

    def _check_frame(self, table: FloatArray, d1: FloatArray, speed: FloatArray, size: float, tol: float) -> None:
        """Refuse a tangent frame through a tangent reversal and a Frenet frame through zero curvature."""
        if self.frame == "tangent":
            cosang = (d1 / speed[:, None]) @ self._e0
            if np.any(cosang <= -1.0 + 1e-4):
                k = int(np.argmin(cosang))
                raise ValueError("path: frame='tangent' is undefined where the tangent reverses direction "
                                 f"(e . e0 = {cosang[k]:.6g} at s = {table[k]:.17g}); use frame='rmf'")
        if self.frame == "frenet":
            d2 = self.path._derivative(table, 2)
            kappa = np.linalg.norm(np.cross(d1, d2), axis=-1) / speed ** 3
            if np.any(kappa * size <= tol):
                k = int(np.argmin(kappa))
                raise ValueError("path: frame='frenet' needs non-zero curvature everywhere, got curvature "
                                 f"{kappa[k]:.3g} at s = {table[k]:.17g} (a straight piece has no Frenet frame); "
                                 "use frame='tangent' or 'rmf'")
            self._f0 = self._frenet_rows(Jet.const(d1[:1]), Jet.const(d2[:1])).v[0]

    # -- frames ------------------------------------------------------------
    @staticmethod
    def _frenet_rows(d1: Jet, d2: Jet) -> Jet:
        e = jet_unit(d1)
        n = jet_unit(d2 - e * jet_dot(d2, e).expand())
        return jet_stack_rows([e, n, jet_cross(e, n)])

    def _build_rmf(self, table: FloatArray, c: FloatArray, e: FloatArray) -> None:
        n = len(table)
        helper = np.eye(3)[int(np.argmin(np.abs(e[0])))]
        r = np.empty_like(e)
        r0 = np.cross(e[0], helper)
        r[0] = r0 / np.linalg.norm(r0)
        # double reflection (Wang et al. 2008, Algorithm "double reflection"); sequential by nature
        for i in range(n - 1):
            v1 = c[i + 1] - c[i]
            c1 = v1 @ v1
            rl = r[i] - (2.0 / c1) * (v1 @ r[i]) * v1
            tl = e[i] - (2.0 / c1) * (v1 @ e[i]) * v1
            v2 = e[i + 1] - tl
            c2 = v2 @ v2
            ri = rl - (2.0 / c2) * (v2 @ rl) * v2 if c2 > 0 else rl
            ri = ri - (ri @ e[i + 1]) * e[i + 1]
            r[i + 1] = ri / np.linalg.norm(ri)
        # twist from the minimal-rotation transport over each interval onto the next node frame,
        # and the exact twist rate of that transport at the interval's end (zero at its start)
        d2 = self.path._derivative(table, 2)
        ejet = jet_unit(Jet(self.path._derivative(table, 1), d2, np.zeros_like(d2)))
        rot = _minrot_matrix(Jet.const(e[:-1]), ejet[1:])
        u = np.einsum("ni,nij->nj", r[:-1], rot.v)
        du = np.einsum("ni,nij->nj", r[:-1], rot.d1)
        cr = np.cross(u, r[1:])
        phi = np.arctan2(np.einsum("ni,ni->n", cr, e[1:]), np.einsum("ni,ni->n", u, r[1:]))
        rate_end = -np.einsum("ni,ni->n", du, np.cross(e[1:], u))
        self._rmf_s, self._rmf_e, self._rmf_r, self._rmf_phi = table, e, r, phi
        self._rmf_rate = rate_end
        self._f0 = np.stack([e[0], r[0], np.cross(e[0], r[0])])

    def _rmf_rows(self, s: FloatArray, e: Jet) -> Jet:
        """Rows (e, r, e x r) of the interpolated rotation-minimizing frame at s."""
        tab = self._rmf_s
        k = np.clip(np.searchsorted(tab, s, side="right") - 1, 0, len(tab) - 2)
        h = tab[k + 1] - tab[k]
        ek, rk, phik = self._rmf_e[k], self._rmf_r[k], self._rmf_phi[k]
        rot = _minrot_matrix(Jet.const(ek), e)
        u = (Jet.const(rk).expand(-1) * rot).sum(-2)
        # cubic Hermite twist: theta(s_k) = 0, theta'(s_k) = 0, theta(s_k+1) = phi_k (double
        # reflection), theta'(s_k+1) = minus the transport's own twist rate there, so the frame
        # is rotation-minimizing at every node and Q_s is continuous across nodes
        x = (s - tab[k]) / h
        wk = self._rmf_rate[k] * h
        theta = Jet(phik * (3 * x ** 2 - 2 * x ** 3) + wk * (x ** 3 - x ** 2),
                    (phik * (6 * x - 6 * x ** 2) + wk * (3 * x ** 2 - 2 * x)) / h,
                    (phik * (6 - 12 * x) + wk * (6 * x - 2)) / h ** 2)
        ct, st = theta.cos().expand(), theta.sin().expand()
        r = u * ct + jet_cross(e, u) * st
        return jet_stack_rows([e, r, jet_cross(e, r)])

    def _frame_jet(self, s: FloatArray) -> Jet:
        """Row-vector frame rotation M(s) with its first and second s-derivatives, (..., 3, 3)."""
        need = 2 if self.frame != "frenet" else 3
        ds = _path_derivatives(self.path, s, need + 1)
        d1 = Jet(ds[1], ds[2], ds[3])
        if self.frame == "tangent":
            return _minrot_matrix(self._e0, jet_unit(d1))
        if self.frame == "frenet":
            rows = self._frenet_rows(d1, Jet(ds[2], ds[3], ds[4]))
        else:
            rows = self._rmf_rows(s, jet_unit(d1))
        f0t = np.swapaxes(self._f0, -1, -2)
        return Jet(*(np.einsum("ij,...jk->...ik", f0t, part) for part in rows.parts()))

    def _path_transform_jet(self, s_in: Any) -> list[FloatArray]:
        s = np.asarray(s_in, dtype=np.float64)
        mj = self._frame_jet(s)
        cs = _path_derivatives(self.path, s, 2)
        out = []
        for order, (m, cd) in enumerate(zip(mj.parts(), cs)):
            t = np.zeros(s.shape + (4, 4))
            t[..., :3, :3] = m
            t[..., 3, :3] = cd - np.einsum("i,...ij->...j", self._c0, m)
            if order == 0:
                t[..., 3, 3] = 1.0
            out.append(t)
        return out

    def _path_T(self, s: Any) -> FloatArray:
        return self._path_transform_jet(s)[0]

    def _path_dT(self, s: Any, n: int) -> FloatArray:
        return self._path_transform_jet(s)[n]

    def _transform_jet(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        m0, m1, m2 = self._path_transform_jet(s)
        return m0, m1, m2

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """The profile's breakpoints in t and the path's in s (the table nodes of the ``"rmf"``
        frame are not listed: the frame is C1 there and its Q_ss jump is O(h^2) of the table step)."""
        return self.profile.breakpoints(), self.path.breakpoints()

    def __repr__(self) -> str:
        return f"PathSweep(profile={self.profile!r}, path={self.path!r}, frame={self.frame!r})"
