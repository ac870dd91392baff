"""Surfaces of revolution (Sec. 6-2, Eq. 6-1 to 6-13).

:class:`Revolution` turns a profile curve P(t) right-handed by phi about an axis through
``axis_point`` along ``axis_direction`` (phi = 0 reproduces the profile), in the direct
(Rodrigues) form

    w = P(t) - a0,  w_a = (w . n) n,  w_r = w - w_a,  w_b = n x w,
    Q(t, phi) = a0 + w_a + w_r cos(phi) + w_b sin(phi),

which for the x axis and a profile in the xy plane is exactly Eq. 6-1, and for any axis the
point of the text's matrix chain of Eq. 6-9 without its singular case (axis along x).
Derivatives per Eq. 6-11 / 6-12. The text's matrix form is offered too (:func:`s_matrix`,
:func:`axis_alignment`, :func:`matrix_form_point`; see ``docs/analytic.md``).
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .. import _validate as V
from .._types import FloatArray
from ..base import Curve, Derivatives, Surface
from ..quadrature import interior_breaks

Split = tuple[FloatArray, FloatArray, FloatArray]

__all__ = ["Revolution", "s_matrix", "AxisAlignment", "axis_alignment", "matrix_form_point"]

_TWO_PI = 2.0 * np.pi


def s_matrix(phi: Any, derivative: int = 0) -> FloatArray:
    """The rotation matrix [S] of Eq. 6-8 / 6-10 (about x, profile in the xy plane), or its derivative.

    Parameters
    ----------
    phi : array_like
        Rotation angle(s), any shape.
    derivative : int
        0 for [S]; 1 or 2 for d[S]/dphi, d^2[S]/dphi^2 (the [S'] of Eq. 6-12).

    Returns
    -------
    (..., 4, 4) ndarray
        ``phi.shape + (4, 4)``. Row 3 is zero: [S] drops the profile's z, as in the text,
        which assumes the profile lies in the xy plane.
    """
    derivative = V.integer("derivative", derivative, minimum=0)
    if derivative > 2:
        raise ValueError(f"derivative: expected 0, 1 or 2, got {derivative}")
    phi = V.finite_array("phi", phi)
    c, s = np.cos(phi), np.sin(phi)
    out = np.zeros(phi.shape + (4, 4))
    if derivative == 0:
        out[..., 0, 0] = 1.0
        out[..., 3, 3] = 1.0
        out[..., 1, 1], out[..., 1, 2] = c, s
    elif derivative == 1:
        out[..., 1, 1], out[..., 1, 2] = -s, c
    else:
        out[..., 1, 1], out[..., 1, 2] = -c, -s
    return out


class AxisAlignment(NamedTuple):
    """The matrices of Eq. 6-9 for an axis through ``a0`` with direction cosines ``c``.

    All are 4x4 in the row-vector convention. ``M1 = Tr @ Rx @ Ry`` takes the axis onto
    +z (Ex. 6-3's [M1]); ``M2 = M1 @ Ry_bar`` takes it onto +x (Ex. 6-3's [M2]); ``M2_inv``
    is the placement ``[R̄y]^-1 [Ry]^-1 [Rx]^-1 [Tr]^-1``.
    """

    a0: FloatArray
    c: FloatArray
    d: float
    Tr: FloatArray
    Rx: FloatArray
    Ry: FloatArray
    Ry_bar: FloatArray
    M1: FloatArray
    M2: FloatArray
    M2_inv: FloatArray

    def tr_x(self, h: float) -> FloatArray:
        """Translation by ``h`` along x, the [Tr_x] placing the profile's center on the aligned axis."""
        m = np.eye(4)
        m[3, 0] = V.scalar("h", h)
        return m

    def placement(self, h: float = 0.0) -> FloatArray:
        """[Tr_x(h)][M2]^-1: from the x-axis construction of Eq. 6-9 to its place in space."""
        return self.tr_x(h) @ self.M2_inv


def axis_alignment(axis_point: Any, axis_direction: Any) -> AxisAlignment:
    """Build the text's chain [Tr][Rx][Ry][R̄y] of Eq. 6-9 from Eq. 3-22 to 3-24.

    Parameters
    ----------
    axis_point : (3,) array_like
        a0, a point of the axis.
    axis_direction : (3,) array_like
        Direction of the axis (e.g. a1 - a0); normalised to the direction cosines c (Eq. 3-26).

    Returns
    -------
    AxisAlignment

    Notes
    -----
    Implements Eq. 3-22 (translate a0 to the origin), Eq. 3-23 (rotate about x by alpha with
    cos(alpha) = c_z / d, sin(alpha) = c_y / d, d = sqrt(c_y^2 + c_z^2), Eq. 3-18), Eq. 3-24
    (rotate about y bringing the axis onto z) and the extra +90 degree rotation about y
    ([R̄y], Eq. 3-8) that puts it onto x. When d = 0 the axis is already in the xz plane
    and [Rx] is the identity (the case the text's formulas leave undefined).
    """
    a0 = V.point("axis_point", axis_point)
    c = V.direction("axis_direction", axis_direction)
    cx, cy, cz = c
    d = float(np.hypot(cy, cz))
    tr = np.eye(4)
    tr[3, :3] = -a0
    rx = np.eye(4)
    if d > 1e-15:
        rx[1, 1], rx[1, 2] = cz / d, cy / d
        rx[2, 1], rx[2, 2] = -cy / d, cz / d
    ry = np.eye(4)
    ry[0, 0], ry[0, 2] = d, cx
    ry[2, 0], ry[2, 2] = -cx, d
    ry_bar = np.eye(4)
    ry_bar[0, 0], ry_bar[0, 2] = 0.0, -1.0
    ry_bar[2, 0], ry_bar[2, 2] = 1.0, 0.0
    m1 = tr @ rx @ ry
    m2 = m1 @ ry_bar
    # the inverse of a rigid motion [R 0; t 1] is [R^T 0; -t R^T 1]: exact, no solve
    m2_inv = np.eye(4)
    m2_inv[:3, :3] = m2[:3, :3].T
    m2_inv[3, :3] = -m2[3, :3] @ m2[:3, :3].T
    return AxisAlignment(a0, c, d, tr, rx, ry, ry_bar, m1, m2, m2_inv)


def matrix_form_point(tng: Any, phi: Any, placement: Any = None) -> FloatArray:
    """Q = [T][N][G] [S(phi)] [placement] in homogeneous coordinates (Eq. 6-7, 6-9).

    Parameters
    ----------
    tng : (..., 4) array_like
        The homogeneous profile row(s) [T][N][G] = [x y z 1] (profile in the xy plane).
    phi : array_like
        Rotation angle(s), broadcasting with ``tng[..., 0]``.
    placement : (4, 4) array_like, optional
        [Tr_x][M2]^-1 for an arbitrary axis (:meth:`AxisAlignment.placement`); identity if omitted.

    Returns
    -------
    (..., 4) ndarray
        Homogeneous points [x y z h]; divide by h for Cartesian ones.
    """
    row = V.finite_array("tng", tng, last=4)
    s = s_matrix(phi)
    q = np.einsum("...i,...ij->...j", row, s)
    if placement is not None:
        q = q @ V.matrix4("placement", placement)
    out: FloatArray = q
    return out


def _turn_points(a: FloatArray | None, r: FloatArray, b: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """a + c r + s b pointwise (r * c already has the full shape: r and b share theirs), in place."""
    out = r * c
    out += b * s
    if a is not None:
        out += a
    return out


def _turn_grid(a: FloatArray | None, r: FloatArray, b: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """a + c r + s b on the grid: (nt, 3) profile parts by (nphi,) factors, (nt, nphi, 3).

    Component by component (each a contiguous (nt, nphi) product): the broadcast of (nt, 1, 3)
    by (1, nphi, 1) runs inner loops of length 3, 6x slower at 256 x 256.
    """
    out = np.empty((r.shape[0], c.shape[0], 3))
    for k in range(3):
        col = out[:, :, k]
        np.multiply(r[:, k, None], c[None, :], out=col)
        col += b[:, k, None] * s[None, :]
        if a is not None:
            col += a[:, k, None]
    return out


class Revolution(Surface):
    """Surface of revolution Q(t, phi): ``profile`` turned right-handed by phi about an axis.

    Implements Eq. 6-1 (x axis) and Eq. 6-9 (arbitrary axis) in the direct rotation form
    given in the module docstring; derivatives per Eq. 6-11 and 6-12; normal Eq. 6-13.

    Parameters
    ----------
    profile : Curve
        The generating curve P(t); its domain is the t-domain of the surface.
    axis_point : (3,) array_like
        A point a0 of the axis.
    axis_direction : (3,) array_like
        Direction of the axis, non-zero; stored normalised. Right-handed about it.
    angle : float
        Sweep angle in (0, 2 pi]; phi runs over [0, angle].

    Attributes
    ----------
    profile, axis_point, axis_direction, angle
    param_names : ("t", "phi")
    """

    param_names = ("t", "phi")

    def __init__(self, profile: Curve, axis_point: Any = (0.0, 0.0, 0.0), axis_direction: Any = (1.0, 0.0, 0.0),
                 angle: float = _TWO_PI) -> None:
        if not isinstance(profile, Curve):
            raise ValueError(f"profile: expected a parasurf Curve, got {type(profile).__name__}")
        if profile.max_derivative < 2:
            raise ValueError(f"profile: expected a curve with exact second derivatives, "
                             f"got max_derivative = {profile.max_derivative}")
        self.profile = profile
        self.axis_point = V.point("axis_point", axis_point)
        self.axis_direction = V.direction("axis_direction", axis_direction)
        angle = V.scalar("angle", angle)
        if not (angle > 0.0 and angle <= _TWO_PI * (1.0 + 1e-12)):
            raise ValueError(f"angle: expected a sweep angle in (0, 2 pi], got {angle}")
        self.angle = min(angle, _TWO_PI)

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        lo, hi = self.profile.domain
        return ((lo, hi), (0.0, self.angle))

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """The profile's breakpoints and its axis crossings in t (|Q_t x Q_phi| has a kink where
        rho = 0); none in phi."""
        lo, hi = self.profile.domain
        return interior_breaks(np.concatenate([self.profile.breakpoints(), self.axis_touches()]), lo, hi), np.empty(0)

    def axial_radial(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Axial coordinate z(t), squared radius rho(t)^2 and z'(t) of the profile about the axis.

        Parameters
        ----------
        t : ndarray, any shape
            Profile parameters in its domain.

        Returns
        -------
        (ndarray, ndarray, ndarray), each ``t.shape``
        """
        d = self.axis_direction
        p = self.profile.evaluate(t) - self.axis_point
        z = p @ d
        radial = p - z[..., None] * d     # not |p|^2 - z^2, which cancels far along the axis
        rho2 = np.einsum("...i,...i->...", radial, radial)
        dz = self.profile.derivative(t, 1) @ d
        return z, rho2, dz

    def axis_touches(self, n: int = 1025, iterations: int = 60) -> FloatArray:
        """Interior profile parameters where the profile meets the axis (rho = 0).

        Found as the zeros of g = d(rho^2)/dt / 2 = w . w' - z z' (w = P - a, z = w . d) bracketed
        on ``n`` samples and refined by Newton steps on g kept inside the bracket (a bisection
        where a step leaves it), at most ``iterations`` of them; kept where rho <= 1e-9 of the
        profile's extent. The result is kept for the profile and axis it was found for: the
        quadrature, the extent and the sampler each ask for it.

        Returns
        -------
        ndarray, (k,)
        """
        key = (self.profile, self.axis_point.tobytes(), self.axis_direction.tobytes(), n, iterations)
        cached = getattr(self, "_touches", None)
        if cached is None or cached[0][0] is not key[0] or cached[0][1:] != key[1:]:
            cached = self._touches = (key, self._axis_touches(n, iterations))
        roots: FloatArray = cached[1].copy()
        return roots

    def _axis_touches(self, n: int, iterations: int) -> FloatArray:
        lo, hi = self.profile.domain
        a, d = self.axis_point, self.axis_direction
        curve = self.profile

        def g(tt: FloatArray) -> FloatArray:
            w = curve._evaluate(tt) - a
            dw = curve._derivative(tt, 1)
            out: FloatArray = np.einsum("...i,...i->...", w, dw) - (w @ d) * (dw @ d)
            return out

        t = np.linspace(lo, hi, n)
        gt = g(t)
        idx = np.nonzero((gt[:-1] < 0) & (gt[1:] >= 0))[0]       # minima of rho^2
        if idx.size == 0:
            return np.empty(0)
        left, right = t[idx], t[idx + 1]
        x = np.where(gt[idx + 1] == 0.0, right, 0.5 * (left + right))   # a root on a sample stays there
        done = gt[idx + 1] == 0.0
        accuracy = 4.0 * np.finfo(float).eps * max(hi - lo, abs(lo), abs(hi))
        before = right - left          # the step before last: a Newton step must halve it (rtsafe)
        last = before.copy()
        for _ in range(iterations):
            if done.all():
                break
            w = curve._evaluate(x) - a
            dw, ddw = curve._derivative(x, 1), curve._derivative(x, 2)
            z, dz, ddz = w @ d, dw @ d, ddw @ d
            gx = np.einsum("...i,...i->...", w, dw) - z * dz
            dg = np.einsum("...i,...i->...", dw, dw) + np.einsum("...i,...i->...", w, ddw) - dz * dz - z * ddz
            with np.errstate(divide="ignore", invalid="ignore"):
                delta = gx / dg
            done |= (gx == 0.0) | (np.abs(delta) <= accuracy) | (right - left <= accuracy)
            neg = gx < 0
            left, right = np.where(neg, x, left), np.where(neg, right, x)
            step = x - delta
            newton = np.isfinite(step) & (step > left) & (step < right) & (2.0 * np.abs(delta) <= before)
            new = np.where(done, np.where(newton, step, x), np.where(newton, step, 0.5 * (left + right)))
            before, last = last, np.abs(new - x)
            x = new
        _, rho2, _ = self.axial_radial(x)
        tol = 1e-9 * max(self.profile.extent(), 1e-300)
        out: FloatArray = x[np.sqrt(rho2) <= tol]
        return out

    @property
    def is_full_turn(self) -> bool:
        """True when the profile is turned through the whole 2 pi (a closed surface in phi)."""
        return self.angle >= _TWO_PI * (1.0 - 1e-12)

    # -- the rotation split of a profile point / vector ---------------------
    def _split_point(self, p: FloatArray) -> Split:
        """Axial part (with a0), radial part and n x radial of P - a0; each (..., 3)."""
        n = self.axis_direction
        w = p - self.axis_point
        wa = (w @ n)[..., None] * n
        wr = w - wa
        return self.axis_point + wa, wr, np.cross(n, wr)

    def _split_vector(self, v: FloatArray) -> Split:
        n = self.axis_direction
        va = (v @ n)[..., None] * n
        return va, v - va, np.cross(n, v)

    # -- hooks --------------------------------------------------------------
    def _evaluate(self, t: FloatArray, phi: FloatArray) -> FloatArray:
        base, r, b = self._split_point(self.profile._evaluate(t))
        return base + r * np.cos(phi)[..., None] + b * np.sin(phi)[..., None]

    def _grid(self, ts: FloatArray, phis: FloatArray) -> FloatArray:
        base, r, b = self._split_point(self.profile._evaluate(ts))
        return _turn_grid(base, r, b, np.cos(phis), np.sin(phis))

    @staticmethod
    def _assemble(p0: Split, p1: Split, p2: Split, c: FloatArray, s: FloatArray,
                  turn: Callable[..., FloatArray] = _turn_points) -> Derivatives:
        """Eq. 6-11 / 6-12 from the split profile point (p0), first (p1) and second (p2)
        derivatives; ``turn(a, r, b, c, s)`` is a + c r + s b (pointwise, or on the grid)."""
        _, r0, b0 = p0
        a1, r1, b1 = p1
        a2, r2, b2 = p2
        return Derivatives(
            Qu=turn(a1, r1, b1, c, s),
            Qv=turn(None, b0, r0, c, -s),
            Quu=turn(a2, r2, b2, c, s),
            Quv=turn(None, b1, r1, c, -s),
            Qvv=turn(None, r0, b0, -c, -s),
        )

    def _derivatives(self, t: FloatArray, phi: FloatArray) -> Derivatives:
        prof = self.profile
        p0 = self._split_point(prof._evaluate(t))
        p1 = self._split_vector(prof._derivative(t, 1))
        p2 = self._split_vector(prof._derivative(t, 2))
        return self._assemble(p0, p1, p2, np.cos(phi)[..., None], np.sin(phi)[..., None])

    def _grid_derivatives(self, ts: FloatArray, phis: FloatArray) -> Derivatives:
        prof = self.profile
        p0 = self._split_point(prof._evaluate(ts))
        p1 = self._split_vector(prof._derivative(ts, 1))
        p2 = self._split_vector(prof._derivative(ts, 2))
        return self._assemble(p0, p1, p2, np.cos(phis), np.sin(phis), _turn_grid)

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.profile!r}, axis_point={self.axis_point.tolist()}, "
                f"axis_direction={self.axis_direction.tolist()}, angle={self.angle})")
