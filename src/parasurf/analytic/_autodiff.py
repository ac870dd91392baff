"""Derivatives of user code in one parameter: complex step, hyper-dual numbers, jets, differences.

* :func:`complex_step`: f'(s) = Im f(s + i h) / h, h = 1e-30, exact to rounding for code that
  keeps a complex dtype.
* :class:`HyperDual`: f(s + e1 + e2) carries f'' in its e1 e2 part, exact (Fike & Alonso 2011).
* :class:`Jet`: truncated Taylor arithmetic (value, d/ds, d2/ds2) for code written here.
* :func:`richardson`: Ridders' extrapolated differences with an error estimate, the fallback
  where neither exact method passes through the user's code; :func:`five_point` for paths.
* :class:`ParameterFunction`: a user callable s -> array, vectorized or written for one s,
  with the best derivative it admits and the error bound of that derivative recorded.
Background and measured accuracies: ``docs/analytic.md``.
"""
from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from typing import Any, Literal

import numpy as np

from ._types import FloatArray

__all__ = ["CSTEP", "HyperDual", "Jet", "complex_step", "five_point", "richardson", "ParameterFunction",
           "jet_dot", "jet_cross", "jet_unit", "jet_stack_rows", "DerivativeMethod"]

#: the complex step h of f'(s) = Im f(s + i h) / h (no subtraction, so any tiny h works)
CSTEP = 1e-30

Parts = tuple[FloatArray, FloatArray, FloatArray, FloatArray]
DerivativeMethod = Literal["given", "complex-step", "hyper-dual", "richardson", "unavailable"]


# -- hyper-dual numbers ---------------------------------------------------------------
def hd_parts(x: object) -> Parts:
    """The four parts (a, b, c, d) of a hyper-dual or of a real number / array (b = c = d = 0)."""
    if isinstance(x, HyperDual):
        return x.a, x.b, x.c, x.d
    a = np.asarray(x)
    if np.iscomplexobj(a):
        raise TypeError("hyper-dual numbers do not mix with complex numbers")
    a = a.astype(np.float64)
    z = np.zeros_like(a)
    return a, z, z, z


def _hd(x: object) -> HyperDual:
    return x if isinstance(x, HyperDual) else HyperDual(*hd_parts(x))


def _hd_chain(x: HyperDual, f0: FloatArray, f1: FloatArray, f2: FloatArray) -> HyperDual:
    """f(x) for a hyper-dual x given f, f', f'' evaluated at its real part."""
    return HyperDual(f0, f1 * x.b, f1 * x.c, f1 * x.d + f2 * x.b * x.c)


def _hd_mul(x: object, y: object) -> HyperDual:
    xa, xb, xc, xd = hd_parts(x)
    ya, yb, yc, yd = hd_parts(y)
    return HyperDual(xa * ya, xa * yb + xb * ya, xa * yc + xc * ya, xa * yd + xb * yc + xc * yb + xd * ya)


def _hd_recip(y: HyperDual) -> HyperDual:
    a = y.a
    return _hd_chain(y, 1.0 / a, -1.0 / a ** 2, 2.0 / a ** 3)


def _hd_atan2(y_in: object, x_in: object) -> HyperDual:
    y, x = _hd(y_in), _hd(x_in)
    with np.errstate(divide="ignore", invalid="ignore"):
        use_yx = np.abs(x.a) >= np.abs(y.a)
        q1 = _hd_unary(np.arctan, _hd_mul(y, _hd_recip(x)))
        q2 = -_hd_unary(np.arctan, _hd_mul(x, _hd_recip(y)))
    return HyperDual(np.arctan2(y.a, x.a), np.where(use_yx, q1.b, q2.b), np.where(use_yx, q1.c, q2.c),
                     np.where(use_yx, q1.d, q2.d))


def _hd_derivatives(ufunc: np.ufunc, a: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray] | None:
    """(f, f', f'') at ``a`` for the elementwise functions hyper-duals support, else None."""
    one = np.ones_like(a)
    table: dict[np.ufunc, Callable[[], tuple[FloatArray, FloatArray, FloatArray]]] = {
        np.sin: lambda: (np.sin(a), np.cos(a), -np.sin(a)),
        np.cos: lambda: (np.cos(a), -np.sin(a), -np.cos(a)),
        np.tan: lambda: (np.tan(a), 1 + np.tan(a) ** 2, 2 * np.tan(a) * (1 + np.tan(a) ** 2)),
        np.arctan: lambda: (np.arctan(a), 1 / (1 + a * a), -2 * a / (1 + a * a) ** 2),
        np.arcsin: lambda: (np.arcsin(a), (1 - a * a) ** -0.5, a * (1 - a * a) ** -1.5),
        np.arccos: lambda: (np.arccos(a), -((1 - a * a) ** -0.5), -a * (1 - a * a) ** -1.5),
        np.exp: lambda: (np.exp(a), np.exp(a), np.exp(a)),
        np.log: lambda: (np.log(a), 1 / a, -1 / a ** 2),
        np.sqrt: lambda: (np.sqrt(a), 0.5 / np.sqrt(a), -0.25 / (np.sqrt(a) * a)),
        np.square: lambda: (a * a, 2 * a, 2 * one),
        np.sinh: lambda: (np.sinh(a), np.cosh(a), np.sinh(a)),
        np.cosh: lambda: (np.cosh(a), np.sinh(a), np.cosh(a)),
        np.tanh: lambda: (np.tanh(a), 1 - np.tanh(a) ** 2, -2 * np.tanh(a) * (1 - np.tanh(a) ** 2)),
    }
    make = table.get(ufunc)
    return None if make is None else make()


def _hd_unary(ufunc: np.ufunc, x: HyperDual) -> HyperDual:
    if ufunc is np.negative:
        return HyperDual(-x.a, -x.b, -x.c, -x.d)
    if ufunc is np.positive:
        return x
    if ufunc is np.absolute:
        sg = np.sign(x.a)
        return HyperDual(np.abs(x.a), sg * x.b, sg * x.c, sg * x.d)
    f = _hd_derivatives(ufunc, x.a)
    if f is None:
        raise TypeError(f"hyper-dual numbers do not support np.{ufunc.__name__}")
    return _hd_chain(x, *f)


def _hd_power(x: HyperDual, p: object) -> HyperDual:
    if isinstance(p, HyperDual):
        return _hd_unary(np.exp, _hd_mul(p, _hd_unary(np.log, x)))   # x**p = exp(p log x)
    q = np.asarray(p, dtype=np.float64)
    a = x.a
    return _hd_chain(x, a ** q, q * a ** (q - 1), q * (q - 1) * a ** (q - 2))


def _hd_binary(ufunc: np.ufunc, x: object, y: object) -> HyperDual | None:
    """The two-argument ufuncs hyper-duals support, else None."""
    if ufunc in (np.add, np.subtract):
        return HyperDual(*(ufunc(p, q) for p, q in zip(hd_parts(x), hd_parts(y))))
    if ufunc is np.multiply:
        return _hd_mul(x, y)
    if ufunc in (np.true_divide, np.divide):
        if not isinstance(y, HyperDual):
            ya = np.asarray(y, dtype=np.float64)
            return HyperDual(*(p / ya for p in hd_parts(x)))
        return _hd_mul(x, _hd_recip(y))
    if ufunc is np.power:
        return _hd_power(_hd(x), y)
    if ufunc is np.arctan2:
        return _hd_atan2(x, y)
    if ufunc is np.hypot:
        return _hd_unary(np.sqrt, _hd_mul(x, x) + _hd_mul(y, y))
    return None


class HyperDual:
    """Array of hyper-dual numbers a + b e1 + c e2 + d e1 e2 (e1^2 = e2^2 = 0).

    Seeded as ``s + e1 + e2``, ``f(s)`` returns ``f, f', f', f''`` in its four parts, exactly
    (Fike & Alonso 2011). Implements numpy's elementwise arithmetic, powers, sqrt, exp, log, the
    (inverse) trigonometric and hyperbolic functions, arctan2, hypot, ``np.stack``,
    ``np.concatenate``, ``np.*_like``, ``np.broadcast_to``, ``np.moveaxis``, ``np.expand_dims``,
    ``np.swapaxes``, ``np.reshape`` and item assignment; never ``np.asarray`` (that raises).

    Parameters
    ----------
    a, b, c, d : array_like
        The parts, broadcast to one shape.
    """

    __array_priority__ = 1000

    def __init__(self, a: object, b: object, c: object, d: object) -> None:
        parts = np.broadcast_arrays(*(np.asarray(p, dtype=np.float64) for p in (a, b, c, d)))
        self.a, self.b, self.c, self.d = (np.array(p) for p in parts)

    @classmethod
    def seed(cls, s: FloatArray) -> HyperDual:
        """s + e1 + e2: the argument whose image carries f' in b and c and f'' in d."""
        return cls(s, np.ones_like(s), np.ones_like(s), np.zeros_like(s))

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.a.shape)

    @property
    def ndim(self) -> int:
        return int(self.a.ndim)

    @property
    def size(self) -> int:
        return int(self.a.size)

    def __float__(self) -> float:
        raise TypeError("a hyper-dual number cannot be converted to float")

    def __array__(self, dtype: object = None, copy: object = None) -> FloatArray:
        raise TypeError("a hyper-dual number cannot be converted to a plain numpy array")

    def __getitem__(self, idx: Any) -> HyperDual:
        return HyperDual(self.a[idx], self.b[idx], self.c[idx], self.d[idx])

    def __setitem__(self, idx: Any, value: object) -> None:
        va, vb, vc, vd = hd_parts(value)
        self.a[idx], self.b[idx], self.c[idx], self.d[idx] = va, vb, vc, vd

    def reshape(self, *shape: Any) -> HyperDual:
        return HyperDual(*(p.reshape(*shape) for p in (self.a, self.b, self.c, self.d)))

    def ravel(self) -> HyperDual:
        return HyperDual(*(p.ravel() for p in (self.a, self.b, self.c, self.d)))

    def __array_ufunc__(self, ufunc: np.ufunc, method: str, *inputs: Any, **kwargs: Any) -> Any:
        if method != "__call__" or kwargs.get("out") is not None:
            return NotImplemented
        if len(inputs) == 2:
            out = _hd_binary(ufunc, *inputs)
            return NotImplemented if out is None else out
        if len(inputs) == 1:
            return _hd_unary(ufunc, _hd(inputs[0]))
        return NotImplemented

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        if func in (np.stack, np.concatenate):
            seq, rest = args[0], args[1:]
            return HyperDual(*(func([hd_parts(x)[k] for x in seq], *rest, **kwargs) for k in range(4)))
        if func in (np.zeros_like, np.ones_like, np.full_like):
            real = func(np.asarray(args[0].a), *args[1:], **{k: v for k, v in kwargs.items() if k != "dtype"})
            z = np.zeros_like(real, dtype=np.float64)
            return HyperDual(real.astype(np.float64), z, z, z)
        if func in (np.broadcast_to, np.moveaxis, np.expand_dims, np.swapaxes, np.reshape):
            return HyperDual(*(func(p, *args[1:], **kwargs) for p in hd_parts(args[0])))
        return NotImplemented

    def __add__(self, o: object) -> HyperDual:
        return HyperDual(*(p + q for p, q in zip(hd_parts(self), hd_parts(o))))

    def __radd__(self, o: object) -> HyperDual:
        return self.__add__(o)

    def __sub__(self, o: object) -> HyperDual:
        return HyperDual(*(p - q for p, q in zip(hd_parts(self), hd_parts(o))))

    def __rsub__(self, o: object) -> HyperDual:
        return HyperDual(*(q - p for p, q in zip(hd_parts(self), hd_parts(o))))

    def __mul__(self, o: object) -> HyperDual:
        return _hd_mul(self, o)

    def __rmul__(self, o: object) -> HyperDual:
        return _hd_mul(o, self)

    def __truediv__(self, o: object) -> HyperDual:
        out = _hd_binary(np.true_divide, self, o)
        assert out is not None
        return out

    def __rtruediv__(self, o: object) -> HyperDual:
        return _hd_mul(o, _hd_recip(self))

    def __pow__(self, o: object) -> HyperDual:
        return _hd_power(self, o)

    def __neg__(self) -> HyperDual:
        return HyperDual(-self.a, -self.b, -self.c, -self.d)

    def __pos__(self) -> HyperDual:
        return self


def stack_nested(rows: object) -> HyperDual:
    """A nested list whose leaves are numbers or 0-d hyper-duals, as one hyper-dual array."""
    def part(x: object, k: int) -> object:
        if isinstance(x, list | tuple):
            return [part(y, k) for y in x]
        return hd_parts(x)[k]
    return HyperDual(*(np.array(part(rows, k), dtype=np.float64) for k in range(4)))


# -- second-order Taylor jets ---------------------------------------------------------
class Jet:
    """Truncated Taylor arithmetic in one variable: exact value, first and second derivative.

    Parameters
    ----------
    v, d1, d2 : ndarray, one shape
        Value and its first and second derivatives.
    """

    __slots__ = ("v", "d1", "d2")

    def __init__(self, v: FloatArray, d1: FloatArray, d2: FloatArray) -> None:
        self.v, self.d1, self.d2 = v, d1, d2

    @staticmethod
    def const(x: object) -> Jet:
        a = np.asarray(x, dtype=np.float64)
        z = np.zeros_like(a)
        return Jet(a, z, z)

    def __getitem__(self, idx: Any) -> Jet:
        return Jet(self.v[idx], self.d1[idx], self.d2[idx])

    def __add__(self, o: object) -> Jet:
        j = o if isinstance(o, Jet) else Jet.const(o)
        return Jet(self.v + j.v, self.d1 + j.d1, self.d2 + j.d2)

    __radd__ = __add__

    def __sub__(self, o: object) -> Jet:
        j = o if isinstance(o, Jet) else Jet.const(o)
        return Jet(self.v - j.v, self.d1 - j.d1, self.d2 - j.d2)

    def __neg__(self) -> Jet:
        return Jet(-self.v, -self.d1, -self.d2)

    def __mul__(self, o: object) -> Jet:
        if not isinstance(o, Jet):
            c = np.asarray(o, dtype=np.float64)
            return Jet(self.v * c, self.d1 * c, self.d2 * c)
        return Jet(self.v * o.v, self.d1 * o.v + self.v * o.d1, self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2)

    __rmul__ = __mul__

    def sum(self, axis: int = -1) -> Jet:
        return Jet(self.v.sum(axis), self.d1.sum(axis), self.d2.sum(axis))

    def expand(self, axis: int = -1) -> Jet:
        return Jet(np.expand_dims(self.v, axis), np.expand_dims(self.d1, axis), np.expand_dims(self.d2, axis))

    def parts(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        return self.v, self.d1, self.d2

    def chain(self, f0: FloatArray, f1: FloatArray, f2: FloatArray) -> Jet:
        """f(self) given f, f', f'' at the value."""
        return Jet(f0, f1 * self.d1, f1 * self.d2 + f2 * self.d1 ** 2)

    def recip(self) -> Jet:
        v = self.v
        return self.chain(1.0 / v, -1.0 / v ** 2, 2.0 / v ** 3)

    def rsqrt(self) -> Jet:
        v = self.v
        return self.chain(v ** -0.5, -0.5 * v ** -1.5, 0.75 * v ** -2.5)

    def cos(self) -> Jet:
        return self.chain(np.cos(self.v), -np.sin(self.v), -np.cos(self.v))

    def sin(self) -> Jet:
        return self.chain(np.sin(self.v), np.cos(self.v), -np.sin(self.v))


def jet_dot(a: Jet, b: Jet) -> Jet:
    """a . b over the last axis."""
    return (a * b).sum(-1)


def jet_cross(a: Jet, b: Jet) -> Jet:
    """a x b over the last axis (Leibniz rule)."""
    c = np.cross
    return Jet(c(a.v, b.v), c(a.d1, b.v) + c(a.v, b.d1), c(a.d2, b.v) + 2.0 * c(a.d1, b.d1) + c(a.v, b.d2))


def jet_unit(a: Jet) -> Jet:
    """a / |a| over the last axis."""
    return a * jet_dot(a, a).rsqrt().expand()


def jet_stack_rows(rows: Sequence[Jet]) -> Jet:
    """Stack jets of (..., 3) vectors as the rows of (..., k, 3) matrices."""
    return Jet(*(np.stack([r.parts()[k] for r in rows], axis=-2) for k in range(3)))


# -- complex step and differences -----------------------------------------------------
def complex_step(f: Callable[[Any], Any], s: FloatArray, shape: tuple[int, ...]) -> FloatArray | None:
    """Im f(s + i h) / h, or None when ``f`` does not keep a complex dtype of ``s.shape + shape``."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            warnings.simplefilter("error", np.exceptions.ComplexWarning)     # dropping Im is a failure
            val = np.asarray(f(s.astype(np.complex128) + 1j * CSTEP))
    except Exception:  # noqa: BLE001 - any failure means "not complex-safe"
        return None
    if not np.iscomplexobj(val) or val.shape != s.shape + shape:
        return None
    return np.ascontiguousarray(val.imag / CSTEP)


def five_point(f: Callable[[FloatArray], FloatArray], s: FloatArray, lo: float, hi: float,
               count: int) -> list[FloatArray]:
    """First (and second, if count = 2) derivative of f by 5-point stencils kept inside [lo, hi].

    The step is 1e-3 of the domain; near an end the stencil is shifted inside and the derivative
    at s is Taylor-expanded from its centre (relative error ~1e-10 first, ~1e-9 second).
    """
    h = 1e-3 * (hi - lo)
    fwd = s - 2 * h < lo
    bwd = (s + 2 * h > hi) & ~fwd
    offs = np.where(fwd, 2.0, np.where(bwd, -2.0, 0.0))
    c = s + offs * h
    vals = [f(np.clip(c + j * h, lo, hi)) for j in (-2, -1, 0, 1, 2)]
    d1c = (vals[0] - 8 * vals[1] + 8 * vals[3] - vals[4]) / (12 * h)
    d2c = (-vals[0] + 16 * vals[1] - 30 * vals[2] + 16 * vals[3] - vals[4]) / (12 * h * h)
    d3c = (-vals[0] + 2 * vals[1] - 2 * vals[3] + vals[4]) / (2 * h ** 3)
    d4c = (vals[0] - 4 * vals[1] + 6 * vals[2] - 4 * vals[3] + vals[4]) / h ** 4
    dx = (-offs * h)[..., None]
    d1 = d1c + d2c * dx + d3c * dx ** 2 / 2 + d4c * dx ** 3 / 6
    d2 = d2c + d3c * dx + d4c * dx ** 2 / 2
    return [d1, d2][:count]


#: Ridders' tableau: step shrink per row, rows, and the growth that ends it early
_SHRINK, _LEVELS, _SAFE, _SETTLE = 1.4, 15, 2.0, 5
#: factor on the tableau's error estimate in the recorded bound (its estimate alone was up to ~2x low)
_SAFETY = 10.0


def _ridders(quotient: Callable[[float], FloatArray], h0: float, power: int) -> tuple[FloatArray, FloatArray]:
    """Extrapolated limit h -> 0 of ``quotient(h)`` (error series in h^power, h^2 power, ...).

    Ridders' method (Numerical Recipes ``dfridr``), entrywise: the tableau entry with the
    smallest estimated error is kept, and an entry stops improving once rounding makes the
    diagonal grow. Returns the value and that error estimate, both of the quotient's shape.
    """
    h = h0
    prev = [quotient(h)]
    best = prev[0].copy()
    err = np.full(best.shape, np.inf)
    active = np.ones(best.shape, dtype=bool)
    for i in range(1, _LEVELS):
        h /= _SHRINK
        row = [quotient(h)]
        fac = _SHRINK ** power
        for j in range(1, len(prev) + 1):
            row.append((row[j - 1] * fac - prev[j - 1]) / (fac - 1.0))
            fac *= _SHRINK ** power
            errt = np.maximum(np.abs(row[j] - row[j - 1]), np.abs(row[j] - prev[j - 1]))
            better = active & (errt <= err)
            best = np.where(better, row[j], best)
            err = np.where(better, errt, err)
        if i >= _SETTLE:    # growth at the large first steps is truncation, not yet rounding
            active &= ~(np.abs(row[-1] - prev[-1]) >= _SAFE * err)
        prev = row
    return best, err


def _extrapolate(f: Callable[[FloatArray], FloatArray], s: FloatArray, order: int, direction: float,
                 step: float) -> tuple[FloatArray, FloatArray]:
    """Ridders from one first step: the value and its bound (safety times estimate plus rounding)."""
    val, e = _ridders(_quotient(f, s, order, direction), step, 2 if direction == 0.0 else 1)
    size = np.max(np.abs(f(s)), axis=0)         # per entry, over the points: |f| may vanish at s
    rounding = 8.0 * np.finfo(np.float64).eps * size / (step / _SHRINK ** (_LEVELS - 1)) ** order
    return val, _SAFETY * e + rounding


def richardson(f: Callable[[FloatArray], FloatArray], s: FloatArray, lo: float, hi: float,
               order: int) -> tuple[FloatArray, FloatArray]:
    """d^order f / ds^order (order 1 or 2) by Ridders' extrapolated differences inside [lo, hi].

    Central differences (errors in h^2, h^4, ...) where s +- (hi - lo)/16 lies in the domain,
    one-sided differences pointing inwards (errors in h, h^2, ...) near its ends; ``f`` is never
    called outside [lo, hi]. Each tableau is run from two first steps, 1/16 and 1/128 of the
    domain (1/32 and 1/256 one-sided), and the entry with the smaller bound is kept: a first
    step too large for the function's own scale shows in its bound.

    Parameters
    ----------
    f : callable
        ``f(s)`` for a float array ``s`` of shape (k,), returning (k, ...).
    s : ndarray, (k,)
        Parameters in [lo, hi].
    lo, hi : float
        The domain.
    order : {1, 2}

    Returns
    -------
    (ndarray, ndarray), each (k, ...)
        The derivative and a conservative bound of its absolute error: ``_SAFETY`` times the
        tableau's estimate plus the rounding of the smallest step, 8 eps |f| / h^order (the
        tableau's own estimate alone can be 0 or a few times too small; see docs/analytic.md).
    """
    h0 = (hi - lo) / 16.0
    central = (s - h0 >= lo) & (s + h0 <= hi)
    forward = ~central & (s - lo <= hi - s)
    out: FloatArray | None = None
    err: FloatArray | None = None
    for mask, direction in ((central, 0.0), (forward, 1.0), (~central & ~forward, -1.0)):
        if not mask.any():
            continue
        first = h0 if direction == 0.0 else h0 / 2.0
        val, bound = _extrapolate(f, s[mask], order, direction, first)
        val2, bound2 = _extrapolate(f, s[mask], order, direction, first / 8.0)
        finer = bound2 < bound
        val, bound = np.where(finer, val2, val), np.where(finer, bound2, bound)
        if out is None or err is None:
            out = np.empty(s.shape + val.shape[1:])
            err = np.empty(s.shape + val.shape[1:])
        out[mask], err[mask] = val, bound
    assert out is not None and err is not None
    return out, err


def _quotient(f: Callable[[FloatArray], FloatArray], s: FloatArray, order: int,
              direction: float) -> Callable[[float], FloatArray]:
    """The difference quotient h -> D_h f(s) of ``order``: central (direction 0) or one-sided (+-1)."""
    f0 = f(s) if order == 2 or direction != 0.0 else None

    def quotient(h: float) -> FloatArray:
        if direction == 0.0:
            if order == 1:
                return (f(s + h) - f(s - h)) / (2.0 * h)
            assert f0 is not None
            return (f(s + h) - 2.0 * f0 + f(s - h)) / (h * h)
        assert f0 is not None
        dh = direction * h
        if order == 1:
            return (f(s + dh) - f0) / dh
        return (f0 - 2.0 * f(s + dh) + f(s + 2.0 * dh)) / (h * h)

    return quotient


# -- a user's callable of one parameter -------------------------------------------------
class _Reported(ValueError):
    """A user-code failure already worded for the user (raised unchanged)."""


class ParameterFunction:
    """A user callable s -> array of shape ``s.shape + shape``, with derivatives in s.

    The callable may be vectorized (numpy on arrays of s) or written for one s (``math``,
    returning a nested list or an array of ``shape``): it is first called on the probe array;
    when that raises, or returns ``shape + probe.shape`` (numpy code written for one s), it is
    called once per element and the results are stacked. Derivatives, in order of preference:
    ``derivative(s, n)`` when given; the complex step (n = 1) and hyper-dual numbers (n = 2,
    and n = 1 without a complex step) where they pass through the code and agree with a
    difference at the probe; else Ridders' differences (:func:`richardson`; for n = 2 of the
    exact first derivative when there is one). :attr:`methods` records the choice per order,
    :attr:`errors` the largest absolute error estimate of the entries met so far (0 for exact).

    Parameters
    ----------
    f : callable
    name : str
        The parameter name in error messages (e.g. ``"transform"``).
    shape : tuple of int
        Shape of one value (``(4, 4)`` for a sweep transform).
    domain : (float, float)
        Where f is defined; differences never leave it.
    probe : ndarray, (k,)
        Parameters in the domain at which the call mode and the derivatives are chosen.
    derivative : callable, optional
        ``derivative(s, n)`` returning d^n f / ds^n, same shape as f.
    derivative_name : str
        Its parameter name in error messages.
    require_exact : bool
        Never fall back to differences: a derivative the exact methods cannot give raises
        ``ValueError`` when it is asked for.
    validate : callable, optional
        ``validate(s, values)`` run on the probe's values before any derivative is tried
        (raises ``ValueError`` for values the caller cannot use).
    """

    def __init__(self, f: Callable[[Any], Any], name: str, shape: tuple[int, ...], domain: tuple[float, float],
                 probe: FloatArray, *, derivative: Callable[[FloatArray, int], Any] | None = None,
                 derivative_name: str = "", require_exact: bool = False,
                 validate: Callable[[FloatArray, FloatArray], None] | None = None) -> None:
        self.f, self.name, self.shape, self.domain = f, name, shape, domain
        self.derivative_function, self.derivative_name = derivative, derivative_name or f"{name}_derivative"
        self.require_exact = require_exact
        self.elementwise = self._detect_elementwise(probe)
        values = self.value(probe)
        if validate is not None:
            validate(probe, values)
        self.errors = [0.0, 0.0]
        self._why: dict[int, str] = {}
        self.methods: list[DerivativeMethod] = ["given", "given"]
        if derivative is None:
            self.methods = [self._choose_first(probe), "unavailable"]
            self.methods[1] = self._choose_second(probe)
            for n in (1, 2):
                if self.methods[n - 1] == "richardson":
                    self.derivative(probe, n)

    # -- calling ----------------------------------------------------------------------
    def _detect_elementwise(self, probe: FloatArray) -> bool:
        """True when f must be called once per s (it rejects arrays or maps them entrywise)."""
        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")        # scalar code fed an array: its warnings are noise
                out = np.asarray(self.f(probe.copy()))
        except Exception:  # noqa: BLE001 - the user's code rejects arrays: try one s at a time
            out = None
        if out is not None and out.shape != self.shape + probe.shape:
            return False
        self.value(probe, elementwise=True)      # raises ValueError naming the failing s
        return True

    def _raw(self, x: Any, elementwise: bool) -> Any:
        """f at x (float, complex or hyper-dual array); one call per entry when elementwise."""
        if not elementwise:
            return self.f(x)
        flat = x.ravel()
        if isinstance(flat, HyperDual):
            return stack_nested([self.f(flat[i]) for i in range(flat.size)]).reshape(*(x.shape + self.shape))
        vals = []
        for i in range(flat.size):
            v = np.asarray(self.f(flat[i].item()))
            if v.shape != self.shape:
                raise _Reported(f"{self.name}: expected an array of shape {self.shape} for one s, got shape "
                                f"{v.shape} at s = {flat[i].real:.17g}")
            vals.append(v)
        if not vals:
            return np.zeros(x.shape + self.shape, dtype=flat.dtype)
        return np.stack(vals).reshape(x.shape + self.shape)

    def _fail(self, s: FloatArray, exc: BaseException, elementwise: bool) -> ValueError:
        """The ValueError naming the parameter and the first s where f fails."""
        if isinstance(exc, _Reported):
            return exc
        for x in s.ravel():
            try:
                self._raw(np.array([x]), elementwise)
            except Exception as one:  # noqa: BLE001 - report the user's own error
                if isinstance(one, _Reported):
                    return one
                return ValueError(f"{self.name}: raised {type(one).__name__} ({one}) at s = {float(x):.17g}")
        return ValueError(f"{self.name}: raised {type(exc).__name__} ({exc}) for s in "
                          f"[{float(s.min()):.17g}, {float(s.max()):.17g}]")

    def check(self, m: object, s: FloatArray, what: str) -> FloatArray:
        """``m`` as a float64 array of shape ``s.shape + shape``, else ValueError naming ``what``."""
        arr = np.asarray(m)
        if arr.shape != s.shape + self.shape:
            raise ValueError(f"{what}: expected an array of shape {s.shape + self.shape} for s of shape {s.shape}, "
                             f"got {arr.shape}")
        return np.asarray(arr, dtype=np.float64)

    def value(self, s: FloatArray, *, elementwise: bool | None = None) -> FloatArray:
        """f(s), shape ``s.shape + shape``; ValueError naming the parameter and s on any failure."""
        mode = self.elementwise if elementwise is None else elementwise
        uniq, inverse = np.unique(s, return_inverse=True) if mode else (s, None)
        try:
            out = self._raw(uniq, mode)
        except _Reported:
            raise
        except Exception as exc:  # noqa: BLE001 - the user's code: report it with the parameter and s
            raise self._fail(uniq, exc, mode) from exc
        m = self.check(out, uniq, self.name)
        if not np.all(np.isfinite(m)):
            bad = np.argwhere(~np.isfinite(m.reshape(uniq.shape + (-1,))).any(-1))[0]
            raise ValueError(f"{self.name}: returned non-finite entries at s = {float(uniq[tuple(bad)]):.17g}")
        return m if inverse is None else m.reshape((-1,) + self.shape)[inverse.ravel()].reshape(s.shape + self.shape)

    # -- derivatives -------------------------------------------------------------------
    def _complex(self, s: FloatArray) -> FloatArray | None:
        return complex_step(lambda z: self._raw(z, self.elementwise), s, self.shape)

    def _hyper(self, s: FloatArray) -> HyperDual | str:
        """f(s + e1 + e2), or why it could not be had."""
        try:
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                m = self._raw(HyperDual.seed(s), self.elementwise)
        except Exception as exc:  # noqa: BLE001 - any failure of the user's code on hyper-duals
            return f"{type(exc).__name__}: {exc}"
        if not isinstance(m, HyperDual):
            return f"the {self.name} returned {type(m).__name__}"
        if m.shape != s.shape + self.shape:
            return f"the {self.name} returned shape {m.shape}"
        return m

    def _agrees(self, exact: FloatArray, s: FloatArray, n: int) -> bool:
        """An exact method's d^n f at the probe against differences: catches code such as abs()."""
        diff, bound = richardson(lambda x: self.value(x), s, *self.domain, n)
        # a difference too coarse for the function (large bound) cannot refute the exact value
        return bool(np.all(np.abs(exact - diff) <= 1e-6 * max(1.0, float(np.max(np.abs(diff)))) + bound))

    def _choose_first(self, probe: FloatArray) -> DerivativeMethod:
        d = self._complex(probe)
        if d is not None and self._agrees(d, probe, 1):
            return "complex-step"
        self._why[1] = (f"{self.name}: the complex-step derivative needs a {self.name} that keeps a complex "
                        f"dtype (it dropped the imaginary part); pass {self.derivative_name}(s, n)")
        hd = self._hyper(probe)
        if isinstance(hd, HyperDual) and self._agrees(hd.b, probe, 1):
            return "hyper-dual"
        return "unavailable" if self.require_exact else "richardson"

    def _choose_second(self, probe: FloatArray) -> DerivativeMethod:
        hd = self._hyper(probe)
        if isinstance(hd, HyperDual) and self._agrees(hd.d, probe, 2):
            return "hyper-dual"
        why = hd if isinstance(hd, str) else "it disagrees with a difference at the probe"
        self._why[2] = (f"{self.name}: the second derivative could not be computed exactly by hyper-dual numbers "
                        f"({why}); pass {self.derivative_name}(s, n)")
        return "unavailable" if self.require_exact else "richardson"

    def derivative(self, s: FloatArray, n: int) -> FloatArray:
        """d^n f / ds^n at s (n = 1, 2), by the method in :attr:`methods`."""
        method = self.methods[n - 1]
        if method == "given":
            assert self.derivative_function is not None
            return self.check(self.derivative_function(s, n), s, self.derivative_name)
        if method == "unavailable":
            raise ValueError(self._why[n])
        if method == "complex-step":
            d = self._complex(s)
            if d is None:
                raise self._fail(s, TypeError("the complex step failed"), self.elementwise)
            return d
        if method == "hyper-dual":
            hd = self._hyper(s)
            if isinstance(hd, str):
                raise self._fail(s, TypeError(hd), self.elementwise)
            return hd.b if n == 1 else hd.d
        return self._difference(s, n)

    def _difference(self, s: FloatArray, n: int) -> FloatArray:
        """Ridders' differences; records the largest error estimate in :attr:`errors`."""
        flat = s.ravel()
        if n == 2 and self.methods[0] != "richardson":
            val, err = richardson(lambda x: self.derivative(x, 1), flat, *self.domain, 1)
        else:
            val, err = richardson(lambda x: self.value(x), flat, *self.domain, n)
        if err.size:
            self.errors[n - 1] = max(self.errors[n - 1], float(np.max(err)))
        return val.reshape(s.shape + self.shape)

