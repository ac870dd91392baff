"""Sweep surfaces, Eq. 6-14 to 6-16 of the text, and profile-along-path sweeps (Ex. 6-6).

A sweep carries a profile curve P(t) through a one-parameter family of 4x4 transformations
(row-vector convention, ``[x y z 1] @ M``):

    Q(t, s) = [P(t) 1] [T(s)]        (Eq. 6-15, 6-16)

Derivatives
-----------
All derivatives are exact (to rounding) wherever the inputs allow it:

* Q_t, Q_tt come from the profile's exact derivatives.
* Q_s, Q_ts, Q_ss need dT/ds and d2T/ds2. When ``transform_derivative(s, n)`` is given it is
  used. Otherwise

  - n = 1 uses the complex step, dT/ds = Im T(s + i h) / h with h = 1e-30: no subtraction,
    so it is exact to rounding for any transform written with numpy operations that keep a
    complex dtype (``np.cos``, ``np.stack``, arithmetic ...). A transform that drops the
    imaginary part (e.g. by writing into a float array) is detected and reported.
  - n = 2 uses hyper-dual numbers (Fike & Alonso 2011): ``f(s + e1 + e2)`` carries the exact
    second derivative in its ``e1 e2`` part, again with no subtraction. The hyper-dual type
    here implements numpy's elementwise ufuncs (arithmetic, powers, sqrt, exp, log, the
    trigonometric and inverse trigonometric functions, arctan2, hypot) and ``np.stack``,
    ``np.concatenate``, ``np.zeros_like``, ``np.ones_like``, ``np.full_like``,
    ``np.broadcast_to``, ``np.moveaxis``, ``np.expand_dims``; item assignment works.
    It does *not* go through ``np.asarray``/``np.array``/``np.zeros(...)[...] = ...``; a
    transform written that way raises a ``ValueError`` asking for ``transform_derivative``.
    Plain finite differences are never used for T.

The named constructors (:meth:`Sweep.translation`, :meth:`Sweep.helical`) and
:class:`PathSweep` supply their derivatives in closed form.

PathSweep frames
----------------
:class:`PathSweep` places the profile in the plane through the path's start point whose
normal is the path's start tangent, and carries it along the path with the profile normal
kept on the path tangent (Ex. 6-6). With e(s) the unit path tangent and M(s) the 3x3
(row-vector) frame rotation, Q(t, s) = C(s) + (P(t) - C(s0)) M(s), C the path.

* ``"tangent"``: M(s) is the minimal rotation taking e(s0) onto e(s) (axis e(s0) x e(s)). For
  a path in the xy plane this is the rotation about z by psi(s) - psi(s0), psi = atan2(e_y, e_x),
  which is the text's [T(s)] of Ex. 6-6. Undefined where the tangent reverses (e . e0 = -1):
  a path whose sampled tangent comes within ~0.8 degrees of -e0 is rejected.
* ``"frenet"``: M(s) maps the start Frenet frame (T, N, B)(s0) onto (T, N, B)(s). Needs
  non-zero curvature everywhere.
* ``"rmf"``: rotation-minimizing frame by the double reflection method (Wang, Juttler, Zheng &
  Liu 2008) on a table of ``rmf_samples`` parameter values; between table nodes the frame is
  the minimal rotation from the node tangent to e(s) followed by a twist about e(s), a cubic
  Hermite in s that starts at zero twist and rate, lands exactly on the next node's frame and
  ends with the rate that cancels the transport's own twist there. The profile normal is
  exactly the path tangent everywhere; the frame is rotation-minimizing exactly at the nodes
  and C1 across them; the twist angle approximates the true RMF with the double reflection
  method's O(h^4) global error (h the table step). Measured on a helix (radius 2, pitch
  2 pi 0.5, s in [0, 4]) against the closed-form RMF (alpha' = -tau |C'|): position error
  relative to the profile radius 8e-6 / 2e-8 / 5e-11 / 1.5e-14 with 9 / 33 / 129 / 1025 nodes
  (default 1025); Q_ss agrees with a 6th-order difference to 1e-9 (the twist's second
  derivative is the Hermite one, O(h^2)). Derivatives are the exact derivatives of this
  interpolated frame.

Frame derivatives need path derivatives one order (tangent, rmf) or two orders (frenet) above
those of the surface: Q_s needs C'' (tangent, rmf) or C''' (frenet), Q_ss one more. Orders up
to ``path.max_derivative`` are the path's exact ones. The next order is taken by the complex
step on the path's highest exact derivative when the path's implementation keeps a complex
dtype (exact). Otherwise, and for any order beyond that, a 5-point difference of the highest
available derivative is used (step 1e-3 of the domain, one-sided near the ends; relative
error ~1e-10 for a first and ~1e-9 for a second difference): the only non-exact derivatives in
this module. With the project's curves (``Line``, ``Polyline``, ``HermiteCubic``,
``ParabolicBlend`` and cubic B-splines give 3 exact orders; ``Ellipse``, ``Parabola``,
``Hyperbola`` and quadratic splines give 2, and none of them passes a complex step, since they
write into float arrays):

* tangent and rmf frames: Q, Q_t, Q_tt, Q_s, Q_ts always exact; Q_ss exact when the path has
  3 exact orders, a difference otherwise;
* frenet: Q, Q_t, Q_tt exact; Q_s, Q_ts exact when the path has 3 exact orders; Q_ss a
  difference (it needs C'''').
"""
from __future__ import annotations

import warnings
from typing import Callable

import numpy as np

from .. import _validate as V
from ..base import Curve, Derivatives, Surface

__all__ = ["Sweep", "PathSweep"]

_CSTEP = 1e-30


# ---------------------------------------------------------------------------
# hyper-dual numbers for exact second derivatives of user transforms
# ---------------------------------------------------------------------------
def _hd_parts(x):
    if isinstance(x, _HyperDual):
        return x.a, x.b, x.c, x.d
    a = np.asarray(x)
    if np.iscomplexobj(a):
        raise TypeError("hyper-dual numbers do not mix with complex numbers")
    z = np.zeros_like(a, dtype=np.float64)
    return a, z, z, z


def _hd_chain(x, f0, f1, f2):
    """f(x) for a hyper-dual x given f, f', f'' evaluated at its real part."""
    return _HyperDual(f0, f1 * x.b, f1 * x.c, f1 * x.d + f2 * x.b * x.c)


def _hd_mul(x, y):
    xa, xb, xc, xd = _hd_parts(x)
    ya, yb, yc, yd = _hd_parts(y)
    return _HyperDual(xa * ya, xa * yb + xb * ya, xa * yc + xc * ya,
                      xa * yd + xb * yc + xc * yb + xd * ya)


def _hd_recip(y):
    a = y.a
    return _hd_chain(y, 1.0 / a, -1.0 / a ** 2, 2.0 / a ** 3)


def _hd_atan2(y, x):
    y = y if isinstance(y, _HyperDual) else _HyperDual(*_hd_parts(y))
    x = x if isinstance(x, _HyperDual) else _HyperDual(*_hd_parts(x))
    with np.errstate(divide="ignore", invalid="ignore"):
        use_yx = np.abs(x.a) >= np.abs(y.a)
        q1 = _hd_unary(np.arctan, _hd_mul(y, _hd_recip(x)))
        q2 = -_hd_unary(np.arctan, _hd_mul(x, _hd_recip(y)))
    pick = lambda p, q: np.where(use_yx, p, q)  # noqa: E731
    return _HyperDual(np.arctan2(y.a, x.a), pick(q1.b, q2.b), pick(q1.c, q2.c), pick(q1.d, q2.d))


def _hd_unary(ufunc, x):
    a = x.a
    if ufunc is np.negative:
        return _HyperDual(-x.a, -x.b, -x.c, -x.d)
    if ufunc is np.positive:
        return x
    if ufunc is np.sin:
        return _hd_chain(x, np.sin(a), np.cos(a), -np.sin(a))
    if ufunc is np.cos:
        return _hd_chain(x, np.cos(a), -np.sin(a), -np.cos(a))
    if ufunc is np.tan:
        t = np.tan(a)
        return _hd_chain(x, t, 1 + t * t, 2 * t * (1 + t * t))
    if ufunc is np.arctan:
        return _hd_chain(x, np.arctan(a), 1 / (1 + a * a), -2 * a / (1 + a * a) ** 2)
    if ufunc is np.arcsin:
        r = 1 - a * a
        return _hd_chain(x, np.arcsin(a), r ** -0.5, a * r ** -1.5)
    if ufunc is np.arccos:
        r = 1 - a * a
        return _hd_chain(x, np.arccos(a), -r ** -0.5, -a * r ** -1.5)
    if ufunc is np.exp:
        e = np.exp(a)
        return _hd_chain(x, e, e, e)
    if ufunc is np.log:
        return _hd_chain(x, np.log(a), 1 / a, -1 / a ** 2)
    if ufunc is np.sqrt:
        r = np.sqrt(a)
        return _hd_chain(x, r, 0.5 / r, -0.25 / (r * a))
    if ufunc is np.square:
        return _hd_chain(x, a * a, 2 * a, 2 * np.ones_like(a))
    if ufunc is np.sinh:
        return _hd_chain(x, np.sinh(a), np.cosh(a), np.sinh(a))
    if ufunc is np.cosh:
        return _hd_chain(x, np.cosh(a), np.sinh(a), np.cosh(a))
    if ufunc is np.tanh:
        t = np.tanh(a)
        return _hd_chain(x, t, 1 - t * t, -2 * t * (1 - t * t))
    if ufunc is np.absolute:
        sg = np.sign(a)
        return _HyperDual(np.abs(a), sg * x.b, sg * x.c, sg * x.d)
    raise TypeError(f"hyper-dual numbers do not support np.{ufunc.__name__}")


def _hd_power(x, p):
    if isinstance(p, _HyperDual):
        # x**p = exp(p log x)
        return _hd_unary(np.exp, _hd_mul(p, _hd_unary(np.log, x)))
    p = np.asarray(p, dtype=np.float64)
    a = x.a
    return _hd_chain(x, a ** p, p * a ** (p - 1), p * (p - 1) * a ** (p - 2))


class _HyperDual:
    """Array of hyper-dual numbers a + b e1 + c e2 + d e1 e2 (e1^2 = e2^2 = 0).

    Seeded as ``s + e1 + e2``, ``f(s)`` returns ``f, f', f', f''`` in its four parts, exactly
    (Fike & Alonso 2011). Only what sweep transforms need is implemented.
    """

    __array_priority__ = 1000

    def __init__(self, a, b, c, d):
        a, b, c, d = np.broadcast_arrays(*(np.asarray(p, dtype=np.float64) for p in (a, b, c, d)))
        self.a, self.b, self.c, self.d = (np.array(p) for p in (a, b, c, d))

    shape = property(lambda self: self.a.shape)
    ndim = property(lambda self: self.a.ndim)
    size = property(lambda self: self.a.size)

    def __float__(self):
        raise TypeError("a hyper-dual number cannot be converted to float")

    def __array__(self, dtype=None, copy=None):
        raise TypeError("a hyper-dual number cannot be converted to a plain numpy array")

    def __getitem__(self, idx):
        return _HyperDual(self.a[idx], self.b[idx], self.c[idx], self.d[idx])

    def __setitem__(self, idx, value):
        va, vb, vc, vd = _hd_parts(value)
        self.a[idx], self.b[idx], self.c[idx], self.d[idx] = va, vb, vc, vd

    def reshape(self, *shape):
        return _HyperDual(*(p.reshape(*shape) for p in (self.a, self.b, self.c, self.d)))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if method != "__call__" or kwargs.get("out") is not None:
            return NotImplemented
        if ufunc in (np.add, np.subtract):
            x, y = (_hd_parts(v) for v in inputs)
            return _HyperDual(*(ufunc(p, q) for p, q in zip(x, y)))
        if ufunc is np.multiply:
            return _hd_mul(*inputs)
        if ufunc in (np.true_divide, np.divide):
            x, y = inputs
            if not isinstance(y, _HyperDual):
                ya = np.asarray(y, dtype=np.float64)
                return _HyperDual(*(p / ya for p in _hd_parts(x)))
            return _hd_mul(x, _hd_recip(y))
        if ufunc is np.power:
            x, p = inputs
            if not isinstance(x, _HyperDual):
                x = _HyperDual(*_hd_parts(x))
            return _hd_power(x, p)
        if ufunc is np.arctan2:
            return _hd_atan2(*inputs)
        if ufunc is np.hypot:
            x, y = inputs
            return _hd_unary(np.sqrt, _hd_mul(x, x) + _hd_mul(y, y))
        if len(inputs) == 1:
            return _hd_unary(ufunc, inputs[0])
        return NotImplemented

    def __array_function__(self, func, types, args, kwargs):
        def parts(seq, k):
            return [_hd_parts(x)[k] for x in seq]
        if func in (np.stack, np.concatenate):
            seq = args[0]
            rest = args[1:]
            return _HyperDual(*(func(parts(seq, k), *rest, **kwargs) for k in range(4)))
        if func in (np.zeros_like, np.ones_like, np.full_like):
            base = np.asarray(args[0].a)
            real = func(base, *args[1:], **{k: v for k, v in kwargs.items() if k != "dtype"})
            z = np.zeros_like(real)
            return _HyperDual(real.astype(np.float64), z, z, z)
        if func in (np.broadcast_to, np.moveaxis, np.expand_dims, np.swapaxes, np.reshape):
            x = args[0]
            return _HyperDual(*(func(p, *args[1:], **kwargs) for p in _hd_parts(x)))
        return NotImplemented

    def __add__(self, o): return np.add(self, o)
    def __radd__(self, o): return np.add(o, self)
    def __sub__(self, o): return np.subtract(self, o)
    def __rsub__(self, o): return np.subtract(o, self)
    def __mul__(self, o): return np.multiply(self, o)
    def __rmul__(self, o): return np.multiply(o, self)
    def __truediv__(self, o): return np.true_divide(self, o)
    def __rtruediv__(self, o): return np.true_divide(o, self)
    def __pow__(self, o): return np.power(self, o)
    def __neg__(self): return np.negative(self)
    def __pos__(self): return self


# ---------------------------------------------------------------------------
# second-order Taylor jets (value, d/ds, d2/ds2) for the path frames
# ---------------------------------------------------------------------------
class _Jet:
    """Truncated Taylor arithmetic in one variable: exact value, first and second derivative."""

    __slots__ = ("v", "d1", "d2")

    def __init__(self, v, d1, d2):
        self.v, self.d1, self.d2 = v, d1, d2

    @staticmethod
    def const(x):
        x = np.asarray(x, dtype=np.float64)
        z = np.zeros_like(x)
        return _Jet(x, z, z)

    def __getitem__(self, idx):
        return _Jet(self.v[idx], self.d1[idx], self.d2[idx])

    def __add__(self, o):
        o = o if isinstance(o, _Jet) else _Jet.const(o)
        return _Jet(self.v + o.v, self.d1 + o.d1, self.d2 + o.d2)

    __radd__ = __add__

    def __sub__(self, o):
        o = o if isinstance(o, _Jet) else _Jet.const(o)
        return _Jet(self.v - o.v, self.d1 - o.d1, self.d2 - o.d2)

    def __neg__(self):
        return _Jet(-self.v, -self.d1, -self.d2)

    def __mul__(self, o):
        if not isinstance(o, _Jet):
            o = np.asarray(o, dtype=np.float64)
            return _Jet(self.v * o, self.d1 * o, self.d2 * o)
        return _Jet(self.v * o.v, self.d1 * o.v + self.v * o.d1,
                    self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2)

    __rmul__ = __mul__

    def sum(self, axis=-1):
        return _Jet(self.v.sum(axis), self.d1.sum(axis), self.d2.sum(axis))

    def expand(self, axis=-1):
        return _Jet(np.expand_dims(self.v, axis), np.expand_dims(self.d1, axis), np.expand_dims(self.d2, axis))

    def chain(self, f0, f1, f2):
        """f(self) given f, f', f'' at the value."""
        return _Jet(f0, f1 * self.d1, f1 * self.d2 + f2 * self.d1 ** 2)

    def recip(self):
        v = self.v
        return self.chain(1.0 / v, -1.0 / v ** 2, 2.0 / v ** 3)

    def rsqrt(self):
        v = self.v
        return self.chain(v ** -0.5, -0.5 * v ** -1.5, 0.75 * v ** -2.5)

    def cos(self):
        return self.chain(np.cos(self.v), -np.sin(self.v), -np.cos(self.v))

    def sin(self):
        return self.chain(np.sin(self.v), np.cos(self.v), -np.sin(self.v))


def _jdot(a: _Jet, b: _Jet) -> _Jet:
    return (a * b).sum(-1)


def _jcross(a: _Jet, b: _Jet) -> _Jet:
    def c(x, y):
        return np.cross(x, y)
    return _Jet(c(a.v, b.v), c(a.d1, b.v) + c(a.v, b.d1),
                c(a.d2, b.v) + 2.0 * c(a.d1, b.d1) + c(a.v, b.d2))


def _junit(a: _Jet) -> _Jet:
    return a * _jdot(a, a).rsqrt().expand()


def _jstack_rows(rows) -> _Jet:
    return _Jet(*(np.stack([getattr(r, k) for r in rows], axis=-2) for k in ("v", "d1", "d2")))


def _minrot_matrix(a, b: _Jet) -> _Jet:
    """Row-vector matrix (jet) of the minimal rotation taking unit ``a`` onto unit ``b``.

    Column form R = c I + [v]x + v v^T / (1 + c), v = a x b, c = a . b (Rodrigues); the
    row-vector matrix is its transpose, c I - [v]x + v v^T / (1 + c).
    """
    a = a if isinstance(a, _Jet) else _Jet.const(np.broadcast_to(a, b.v.shape))
    v = _jcross(a, b)
    c = _jdot(a, b)
    w = (c + 1.0).recip()
    outer = v.expand(-1) * v.expand(-2) * w.expand(-1).expand(-1)
    eye = np.eye(3)
    cI = c.expand(-1).expand(-1) * eye
    z = _Jet.const(np.zeros_like(v.v[..., 0]))
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    rows = [[z, vz, -vy], [-vz, z, vx], [vy, -vx, z]]
    skew = _Jet(*(np.stack([np.stack([getattr(e, k) for e in row], axis=-1) for row in rows], axis=-2)
                  for k in ("v", "d1", "d2")))
    # x @ skew = v x x, the [v]x term of the column form
    return cI + skew + outer


# ---------------------------------------------------------------------------
# path derivatives
# ---------------------------------------------------------------------------
def _path_derivatives(path: Curve, s: np.ndarray, upto: int) -> list[np.ndarray]:
    """[C, C', ..., C^(upto)] at s (validated, inside the domain); see the module notes on exactness."""
    out = [path._evaluate(s)]
    kmax = path.max_derivative
    for n in range(1, min(upto, kmax) + 1):
        out.append(path._derivative(s, n))
    if upto <= kmax:
        return out
    # one order above the path's exact ones: complex step on its highest derivative
    nxt = _complex_step_curve(path, s, kmax)
    if nxt is not None:
        out.append(nxt)
        if upto == kmax + 1:
            return out
        base_order, base = kmax + 1, lambda x: _complex_step_curve(path, x, kmax)
        out_fd = _fd_derivatives(path, s, base, upto - base_order)
        out.extend(out_fd)
        return out
    base = lambda x: path._derivative(x, kmax) if kmax > 0 else path._evaluate(x)  # noqa: E731
    out.extend(_fd_derivatives(path, s, base, upto - kmax))
    return out


def _complex_step_curve(path: Curve, s: np.ndarray, n: int):
    h = _CSTEP
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            z = s.astype(np.complex128) + 1j * h
            val = path._derivative(z, n) if n > 0 else path._evaluate(z)
    except Exception:  # noqa: BLE001 - any failure means "not complex-safe"
        return None
    val = np.asarray(val)
    if not np.iscomplexobj(val) or val.shape != s.shape + (3,):
        return None
    return np.ascontiguousarray(val.imag / h)


def _fd_derivatives(path: Curve, s: np.ndarray, f: Callable, count: int) -> list[np.ndarray]:
    """First (and second, if count = 2) derivative of f by 5-point stencils kept inside the domain."""
    lo, hi = path.domain
    h = 1e-3 * (hi - lo)
    fwd = s - 2 * h < lo
    bwd = (s + 2 * h > hi) & ~fwd
    offs = np.where(fwd, 2.0, np.where(bwd, -2.0, 0.0))
    c = s + offs * h
    vals = [f(np.clip(c + j * h, lo, hi)) for j in (-2, -1, 0, 1, 2)]
    # Taylor-expanded derivative at s of the stencil centred at c = s + offs h
    d1c = (vals[0] - 8 * vals[1] + 8 * vals[3] - vals[4]) / (12 * h)
    d2c = (-vals[0] + 16 * vals[1] - 30 * vals[2] + 16 * vals[3] - vals[4]) / (12 * h * h)
    d3c = (-vals[0] + 2 * vals[1] - 2 * vals[3] + vals[4]) / (2 * h ** 3)
    d4c = (vals[0] - 4 * vals[1] + 6 * vals[2] - 4 * vals[3] + vals[4]) / h ** 4
    dx = (-offs * h)[..., None]
    d1 = d1c + d2c * dx + d3c * dx ** 2 / 2 + d4c * dx ** 3 / 6
    d2 = d2c + d3c * dx + d4c * dx ** 2 / 2
    return [d1, d2][:count]


# ---------------------------------------------------------------------------
# the sweep surface
# ---------------------------------------------------------------------------
class Sweep(Surface):
    """Sweep surface Q(t, s) = [P(t) 1] [T(s)], Eq. 6-14 to 6-16.

    Parameters
    ----------
    profile : Curve
        The swept entity P(t), t in ``profile.domain``.
    transform : callable
        ``transform(s)`` takes a float array of s (any shape) and returns the sweep
        transformations, shape ``s.shape + (4, 4)``, affine, row-vector convention
        (``[x y z 1] @ T``). Stored as :attr:`sweep_transform` (the name ``transform`` is
        the inherited method that moves the surface).
    s_range : (float, float)
        Domain of s; default (0, 1) as in the text.
    transform_derivative : callable, optional
        ``transform_derivative(s, n)`` returning d^n T / ds^n (n = 1, 2), same shape. When
        omitted, n = 1 uses the complex step and n = 2 hyper-dual numbers (module notes).

    Attributes
    ----------
    profile, sweep_transform, s_range, transform_derivative
    kind : str
        ``"general"``, ``"translation"``, ``"helical"`` or ``"path"`` (:class:`PathSweep`).
    params : dict
        The numbers of a named construction (empty for ``"general"``).
    """

    param_names = ("t", "s")

    def __init__(self, profile, transform, s_range=(0.0, 1.0), transform_derivative=None):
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
        self.params: dict = {}
        self._probe()

    def _probe(self):
        s = np.linspace(*self.s_range, 5)
        m = self._T(s)
        if not np.allclose(m[..., :, 3], [0.0, 0.0, 0.0, 1.0], rtol=0.0, atol=1e-12):
            bad = int(np.argmax(np.abs(m[..., :, 3] - [0, 0, 0, 1]).max(-1)))
            raise ValueError("transform: expected affine matrices (last column [0, 0, 0, 1], row-vector convention "
                             f"[x y z 1] @ T), got last column {m[bad, :, 3].tolist()} at s = {s[bad]:.17g}")

    # -- named constructors ------------------------------------------------
    @classmethod
    def translation(cls, profile, vector) -> "Sweep":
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

        def tr(s):
            s = np.asarray(s, dtype=np.float64)
            m = np.broadcast_to(np.eye(4), s.shape + (4, 4)).copy()
            m[..., 3, :3] = s[..., None] * vec
            return m

        def dtr(s, n):
            s = np.asarray(s, dtype=np.float64)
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
    def helical(cls, profile, axis_point, axis_direction, pitch, turns) -> "Sweep":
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
        omega = 2.0 * np.pi * turns
        adv = pitch * turns
        kx = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
        nn = np.outer(n, n)
        eye = np.eye(3)

        def build(s, order):
            s = np.asarray(s, dtype=np.float64)
            th = (omega * s)[..., None, None]
            cth, sth = np.cos(th), np.sin(th)
            if order == 0:
                rcol = cth * eye + sth * kx + (1 - cth) * nn
                tr = adv * s
            elif order == 1:
                rcol = omega * (-sth * eye + cth * kx + sth * nn)
                tr = adv * np.ones_like(s)
            else:
                rcol = omega ** 2 * (-cth * eye - sth * kx + cth * nn)
                tr = np.zeros_like(s)
            m = np.zeros(s.shape + (4, 4))
            lin = np.swapaxes(rcol, -1, -2)  # row-vector matrix
            m[..., :3, :3] = lin
            # Q = c + R (p - c) + adv s n  ->  translation row c - c @ lin (+ advance)
            base = c if order == 0 else np.zeros(3)
            m[..., 3, :3] = base - np.einsum("i,...ij->...j", c, lin) + tr[..., None] * n
            if order == 0:
                m[..., 3, 3] = 1.0
            return m

        out = cls(profile, lambda s: build(s, 0), (0.0, 1.0), lambda s, k: build(s, k))
        out.kind = "helical"
        out.axis_point, out.axis_direction, out.pitch, out.turns = c, n, pitch, turns
        out.params = {"axis_point": c, "axis_direction": n, "pitch": pitch, "turns": turns}
        return out

    # -- transform evaluation ----------------------------------------------
    @property
    def domain(self):
        return (self.profile.domain, self.s_range)

    def _check_T(self, m, s, what):
        m = np.asarray(m)
        if m.shape != s.shape + (4, 4):
            raise ValueError(f"{what}: expected an array of shape {s.shape + (4, 4)} for s of shape {s.shape}, "
                             f"got {m.shape}")
        return m

    def _T(self, s):
        m = self._check_T(self.sweep_transform(s), s, "transform")
        m = np.asarray(m, dtype=np.float64)
        if not np.all(np.isfinite(m)):
            raise ValueError("transform: returned non-finite entries")
        return m

    def _dT(self, s, n):
        if self.transform_derivative is not None:
            m = self._check_T(self.transform_derivative(s, n), s, "transform_derivative")
            return np.asarray(m, dtype=np.float64)
        if n == 1:
            with warnings.catch_warnings():
                warnings.simplefilter("error", np.exceptions.ComplexWarning)
                try:
                    m = np.asarray(self.sweep_transform(s.astype(np.complex128) + 1j * _CSTEP))
                except (np.exceptions.ComplexWarning, TypeError) as exc:
                    m = exc
            if isinstance(m, Exception) or not np.iscomplexobj(m):
                raise ValueError("transform: the complex-step derivative needs a transform that keeps a complex "
                                 "dtype (it dropped the imaginary part); pass transform_derivative(s, n)")
            return self._check_T(m, s, "transform").imag / _CSTEP
        seed = _HyperDual(s, np.ones_like(s), np.ones_like(s), np.zeros_like(s))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m = self.sweep_transform(seed)
        except Exception as exc:  # noqa: BLE001 - any failure of the user's code on hyper-duals
            raise ValueError("transform: the second derivative could not be computed exactly by hyper-dual numbers "
                             f"({type(exc).__name__}: {exc}); pass transform_derivative(s, n)") from None
        if not isinstance(m, _HyperDual):
            raise ValueError("transform: the second derivative could not be computed exactly by hyper-dual numbers "
                             f"(the transform returned {type(m).__name__}); pass transform_derivative(s, n)")
        return self._check_T(m.d, s, "transform")

    def _transform_jet(self, s):
        return self._T(s), self._dT(s, 1), self._dT(s, 2)

    # -- surface hooks -----------------------------------------------------
    @staticmethod
    def _apply(p, m, homogeneous):
        out = np.einsum("...i,...ij->...j", p, m[..., :3, :3])
        return out + m[..., 3, :3] if homogeneous else out

    def _evaluate(self, t, s):
        return self._apply(self.profile._evaluate(t), self._T(s), True)

    def _derivatives(self, t, s):
        p = self.profile._evaluate(t)
        p1 = self.profile._derivative(t, 1)
        p2 = self.profile._derivative(t, 2)
        m0, m1, m2 = self._transform_jet(s)
        ap = self._apply
        return Derivatives(ap(p1, m0, False), ap(p, m1, True), ap(p2, m0, False), ap(p1, m1, False), ap(p, m2, True))

    @staticmethod
    def _gapply(p, m, homogeneous):
        out = np.einsum("ti,sij->tsj", p, m[:, :3, :3])
        return out + m[None, :, 3, :3] if homogeneous else out

    def _grid(self, ts, ss):
        return self._gapply(self.profile._evaluate(ts), self._T(ss), True)

    def _grid_derivatives(self, ts, ss):
        p = self.profile._evaluate(ts)
        p1 = self.profile._derivative(ts, 1)
        p2 = self.profile._derivative(ts, 2)
        m0, m1, m2 = self._transform_jet(ss)
        ga = self._gapply
        return Derivatives(ga(p1, m0, False), ga(p, m1, True), ga(p2, m0, False), ga(p1, m1, False), ga(p, m2, True))

    def __repr__(self):
        return f"Sweep(kind={self.kind!r}, profile={self.profile!r}, s_range={self.s_range})"


class PathSweep(Sweep):
    """Profile carried along a path curve with its plane normal kept on the path tangent (Ex. 6-6).

    Q(t, s) = C(s) + (P(t) - C(s0)) M(s), s in ``path.domain``; M(s) the frame rotation
    (row-vector 3x3) of ``frame`` (see the module notes).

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

    def __init__(self, profile, path, frame="tangent", *, rmf_samples=1025, tol=1e-9):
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
        scale = size / (s1 - s0)
        if np.any(speed <= tol * scale):
            k = int(np.argmin(speed))
            raise ValueError(f"path: expected a non-vanishing tangent, got |C'(s)| = {speed[k]:.3g} "
                             f"at s = {table[k]:.17g}")
        self._c0 = c[0].copy()
        self._e0 = d1[0] / speed[0]
        self._check_profile(profile, tol)
        if frame == "tangent":
            e = d1 / speed[:, None]
            cosang = e @ self._e0
            if np.any(cosang <= -1.0 + 1e-4):
                k = int(np.argmin(cosang))
                raise ValueError("path: frame='tangent' is undefined where the tangent reverses direction "
                                 f"(e . e0 = {cosang[k]:.6g} at s = {table[k]:.17g}); use frame='rmf'")
        if frame == "frenet":
            d2 = path._derivative(table, 2)
            kappa = np.linalg.norm(np.cross(d1, d2), axis=-1) / speed ** 3
            if np.any(kappa * size <= tol):
                k = int(np.argmin(kappa))
                raise ValueError("path: frame='frenet' needs non-zero curvature everywhere, got curvature "
                                 f"{kappa[k]:.3g} at s = {table[k]:.17g} (a straight piece has no Frenet frame); "
                                 "use frame='tangent' or 'rmf'")
            self._f0 = self._frenet_rows(_Jet.const(d1[:1]), _Jet.const(d2[:1])).v[0]
        if frame == "rmf":
            tab = np.linspace(s0, s1, rmf_samples)
            tc, td = path._evaluate(tab), path._derivative(tab, 1)
            self._build_rmf(tab, tc, td / np.linalg.norm(td, axis=-1, keepdims=True))
        super().__init__(profile, self._path_T, (s0, s1), self._path_dT)
        self.kind = "path"
        self.params = {"frame": frame}

    # -- validation ----------------------------------------------------------
    def _check_profile(self, profile, tol):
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

    # -- frames ------------------------------------------------------------
    @staticmethod
    def _frenet_rows(d1: _Jet, d2: _Jet) -> _Jet:
        e = _junit(d1)
        nraw = d2 - e * _jdot(d2, e).expand()
        n = _junit(nraw)
        b = _jcross(e, n)
        return _jstack_rows([e, n, b])

    def _build_rmf(self, table, c, e):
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
        ejet = _junit(_Jet(self.path._derivative(table, 1), d2, np.zeros_like(d2)))
        rot = _minrot_matrix(_Jet.const(e[:-1]), ejet[1:])
        u = np.einsum("ni,nij->nj", r[:-1], rot.v)
        du = np.einsum("ni,nij->nj", r[:-1], rot.d1)
        cr = np.cross(u, r[1:])
        phi = np.arctan2(np.einsum("ni,ni->n", cr, e[1:]), np.einsum("ni,ni->n", u, r[1:]))
        rate_end = -np.einsum("ni,ni->n", du, np.cross(e[1:], u))
        self._rmf_s, self._rmf_e, self._rmf_r, self._rmf_phi = table, e, r, phi
        self._rmf_rate = rate_end
        self._f0 = np.stack([e[0], r[0], np.cross(e[0], r[0])])

    def _frame_jet(self, s) -> _Jet:
        """Row-vector frame rotation M(s) with its first and second s-derivatives, (..., 3, 3)."""
        need = 2 if self.frame != "frenet" else 3
        ds = _path_derivatives(self.path, s, need + 1)
        d1 = _Jet(ds[1], ds[2], ds[3])
        if self.frame == "tangent":
            return _minrot_matrix(self._e0, _junit(d1))
        if self.frame == "frenet":
            d2 = _Jet(ds[2], ds[3], ds[4])
            rows = self._frenet_rows(d1, d2)
        else:
            e = _junit(d1)
            tab = self._rmf_s
            k = np.clip(np.searchsorted(tab, s, side="right") - 1, 0, len(tab) - 2)
            h = tab[k + 1] - tab[k]
            ek, rk, phik = self._rmf_e[k], self._rmf_r[k], self._rmf_phi[k]
            rot = _minrot_matrix(_Jet.const(ek), e)
            u = (_Jet.const(rk).expand(-1) * rot).sum(-2)
            # cubic Hermite twist: theta(s_k) = 0, theta'(s_k) = 0, theta(s_k+1) = phi_k (double
            # reflection), theta'(s_k+1) = minus the transport's own twist rate there, so the frame
            # is rotation-minimizing at every node and Q_s is continuous across nodes
            x = (s - tab[k]) / h
            wk = self._rmf_rate[k] * h
            theta = _Jet(phik * (3 * x ** 2 - 2 * x ** 3) + wk * (x ** 3 - x ** 2),
                         (phik * (6 * x - 6 * x ** 2) + wk * (3 * x ** 2 - 2 * x)) / h,
                         (phik * (6 - 12 * x) + wk * (6 * x - 2)) / h ** 2)
            ct, st = theta.cos().expand(), theta.sin().expand()
            r = u * ct + _jcross(e, u) * st
            rows = _jstack_rows([e, r, _jcross(e, r)])
        f0t = np.swapaxes(self._f0, -1, -2)
        return _Jet(*(np.einsum("ij,...jk->...ik", f0t, getattr(rows, k)) for k in ("v", "d1", "d2")))

    def _path_transform_jet(self, s):
        s = np.asarray(s, dtype=np.float64)
        mj = self._frame_jet(s)
        cs = _path_derivatives(self.path, s, 2)
        out = []
        for order, (m, cd) in enumerate(zip((mj.v, mj.d1, mj.d2), cs)):
            t = np.zeros(s.shape + (4, 4))
            t[..., :3, :3] = m
            t[..., 3, :3] = cd - np.einsum("i,...ij->...j", self._c0, m)
            if order == 0:
                t[..., 3, 3] = 1.0
            out.append(t)
        return out

    def _path_T(self, s):
        return self._path_transform_jet(s)[0]

    def _path_dT(self, s, n):
        return self._path_transform_jet(s)[n]

    def _transform_jet(self, s):
        return tuple(self._path_transform_jet(s))

    def __repr__(self):
        return f"PathSweep(profile={self.profile!r}, path={self.path!r}, frame={self.frame!r})"
