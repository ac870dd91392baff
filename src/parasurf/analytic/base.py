"""Abstract curve and surface types of the analytic layer.

Subclasses implement the private hooks (``_evaluate``, ``_derivative`` for
curves; ``_evaluate``, ``_derivatives`` and optionally ``_grid`` /
``_grid_derivatives`` for surfaces). The public methods validate and broadcast
the parameters once, here, so every subclass gets the same checks and errors.
``breakpoints()`` (where smoothness may drop) and ``extent()`` (the part size every
relative bound uses) are methods too, overridden where a subclass knows more.
"""
from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._blas import pinned
from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from . import _validate as V
from ._types import FloatArray
from .transforms import apply_points, apply_vectors

__all__ = ["Curve", "Surface", "Derivatives", "Tolerances", "TransformedCurve", "TransformedSurface", "extent",
           "EXTENT_SAMPLES", "EXTENT_CURVE_SAMPLES"]

#: uniform samples per direction of :meth:`Surface.extent` (with the breakpoints added); 65 holds
#: the 33-point and 17-point grids used before, and the quarter points of periodic domains
EXTENT_SAMPLES = 65
#: uniform samples of :meth:`Curve.extent` (with the breakpoints added)
EXTENT_CURVE_SAMPLES = 257
_EXTENT_BLOCK = 1 << 17


def _diagonal(lo: FloatArray, hi: FloatArray) -> float:
    return float(np.linalg.norm(hi - lo))


def _extent_parameters(lo: float, hi: float, breaks: FloatArray, n: int) -> FloatArray:
    return np.unique(np.concatenate([np.linspace(lo, hi, n), breaks]))


class Derivatives(NamedTuple):
    """Exact partial derivatives of Q(u, v); each field has the shape of the points, (..., 3)."""

    Qu: FloatArray
    Qv: FloatArray
    Quu: FloatArray
    Quv: FloatArray
    Qvv: FloatArray


class Curve:
    """A parametric space curve P(t), t in ``domain``; points are (..., 3) float64.

    Subclasses implement ``domain``, ``_evaluate(t)`` and ``_derivative(t, n)`` with
    ``t`` an already validated float64 array.
    """

    #: highest derivative order ``derivative`` accepts
    max_derivative: int = 2

    @property
    def domain(self) -> tuple[float, float]:
        raise NotImplementedError

    @pinned  # BLAS on one thread whatever the caller's setting (parasurf._blas)
    def evaluate(self, t: Any) -> FloatArray:
        """Points P(t), shape ``t.shape + (3,)``; ``t`` outside ``domain`` raises ``ValueError``."""
        return self._evaluate(self._param(t))

    def __call__(self, t: Any) -> FloatArray:
        return self.evaluate(t)

    @pinned
    def derivative(self, t: Any, n: int = 1) -> FloatArray:
        """Exact n-th derivative d^n P / dt^n, shape ``t.shape + (3,)``."""
        n = V.integer("n", n, minimum=1)
        if n > self.max_derivative:
            raise ValueError(f"n: expected a derivative order from 1 to {self.max_derivative}, got {n}")
        return self._derivative(self._param(t), n)

    def transform(self, m: Any) -> Curve:
        """A new curve moved by the 4x4 matrix ``m`` (row-vector convention, ``[x y z 1] @ m``)."""
        return TransformedCurve(self, m)

    def breakpoints(self) -> FloatArray:
        """Interior parameters where the curve may be less smooth than elsewhere, sorted, unique.

        Knots of splines (each distinct knot once, whatever its multiplicity m; a degree-p
        spline is C^(p - m) there), polyline vertices; empty for a curve smooth on its domain
        (the default). Quadrature panels and sample grids are aligned with them.

        Returns
        -------
        ndarray, (k,)
        """
        return np.empty(0)

    def extent(self) -> float:
        """Bounding-box diagonal of the curve: the size its relative bounds use.

        Sampled at ``EXTENT_CURVE_SAMPLES`` uniform parameters and every breakpoint (a
        polygon's corners are its extreme points), so it never exceeds the true diagonal.

        Examples
        --------
        >>> from parasurf.analytic.curves import Line
        >>> Line([0, 0, 0], [3, 4, 0]).extent()
        5.0
        """
        lo, hi = self.domain
        p = self._evaluate(_extent_parameters(lo, hi, self.breakpoints(), EXTENT_CURVE_SAMPLES))
        return _diagonal(p.min(axis=0), p.max(axis=0))

    def _param(self, t: Any) -> FloatArray:
        lo, hi = self.domain
        return V.parameter("t", t, lo, hi, slack=DEFAULT_TOLERANCES.parameter)

    def _evaluate(self, t: FloatArray) -> FloatArray:
        raise NotImplementedError

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        raise NotImplementedError


class TransformedCurve(Curve):
    """``base`` moved by the affine matrix ``matrix``: P'(t) = [P(t) 1] @ M."""

    def __init__(self, base: Curve, matrix: Any) -> None:
        if not isinstance(base, Curve):
            raise ValueError(f"base: expected a parasurf Curve, got {type(base).__name__}")
        self.base = base
        self.matrix = V.matrix4("matrix", matrix)
        self.max_derivative = base.max_derivative

    @property
    def domain(self) -> tuple[float, float]:
        return self.base.domain

    def breakpoints(self) -> FloatArray:
        return self.base.breakpoints()

    def _evaluate(self, t: FloatArray) -> FloatArray:
        return apply_points(self.base._evaluate(t), self.matrix)

    def _derivative(self, t: FloatArray, n: int) -> FloatArray:
        return apply_vectors(self.base._derivative(t, n), self.matrix)

    def transform(self, m: Any) -> Curve:
        return TransformedCurve(self.base, self.matrix @ V.matrix4("m", m))

    def __repr__(self) -> str:
        return f"TransformedCurve({self.base!r}, matrix=...)"


class Surface:
    """A biparametric surface Q(u, v) over ``domain = ((u0, u1), (v0, v1))``.

    ``param_names`` names the two parameters as the text does (``("t", "phi")``
    for revolutions, ``("t", "s")`` for sweeps, ``("u", "w")`` for patches); error
    messages use them.

    Subclasses implement ``domain``, ``_evaluate(u, v)`` and ``_derivatives(u, v)``
    on broadcast float64 arrays of equal shape; ``_grid`` and ``_grid_derivatives``
    default to those on a meshgrid and are overridden where a tensor-product
    evaluation is faster.
    """

    param_names: tuple[str, str] = ("u", "v")

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        raise NotImplementedError

    # -- public API ------------------------------------------------------
    @pinned
    def evaluate(self, u: Any, v: Any) -> FloatArray:
        """Points Q(u, v); ``u`` and ``v`` broadcast like numpy; shape ``broadcast + (3,)``."""
        u, v = self._params(u, v)
        return self._evaluate(u, v)

    def __call__(self, u: Any, v: Any) -> FloatArray:
        return self.evaluate(u, v)

    @pinned
    def grid(self, us: Any, vs: Any) -> FloatArray:
        """Points on the tensor grid ``us x vs``: shape ``(len(us), len(vs), 3)``."""
        us, vs = self._grid_params(us, vs)
        return self._grid(us, vs)

    @pinned
    def derivatives(self, u: Any, v: Any) -> Derivatives:
        """Exact Q_u, Q_v, Q_uu, Q_uv, Q_vv at broadcast (u, v)."""
        u, v = self._params(u, v)
        return self._derivatives(u, v)

    @pinned
    def grid_derivatives(self, us: Any, vs: Any) -> Derivatives:
        """Exact derivatives on the tensor grid ``us x vs``, each ``(len(us), len(vs), 3)``."""
        us, vs = self._grid_params(us, vs)
        return self._grid_derivatives(us, vs)

    def normal(self, u: Any, v: Any, unit: bool = True) -> FloatArray:
        """Surface normal n = Q_u x Q_v (Eq. 6-13), normalised when ``unit``.

        At a degenerate point (|n| = 0, e.g. a pole of a sphere) the unit normal is NaN;
        callers that need a value there take the limit themselves.
        """
        d = self.derivatives(u, v)
        n: FloatArray = np.cross(d.Qu, d.Qv)
        if not unit:
            return n
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.nan)

    def transform(self, m: Any) -> Surface:
        """A new surface moved by the 4x4 matrix ``m`` (row-vector convention)."""
        return TransformedSurface(self, m)

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """Interior parameters in u and in v where the surface may be less smooth, each sorted, unique.

        Knots of spline patches, profile and path breakpoints of sweeps, boundary-curve
        breakpoints of ruled and Coons surfaces, profile breakpoints and axis crossings of
        revolutions; empty for a surface smooth on its domain (the default).

        Returns
        -------
        (ndarray, ndarray), (k_u,) and (k_v,)
        """
        return np.empty(0), np.empty(0)

    def extent(self) -> float:
        """Bounding-box diagonal of the surface: the part size every relative bound uses.

        One definition for the whole project: the points of the tensor grid of
        ``EXTENT_SAMPLES`` uniform parameters per direction plus every breakpoint (corners
        and creases are where a patch's extremes tend to be). Never above the true diagonal;
        exact for the quadrics, whose extremes sit on the quarter points of their domains.

        Examples
        --------
        >>> from parasurf.analytic.surfaces.quadrics import Sphere
        >>> round(Sphere(1.0).extent() ** 2, 12)
        12.0
        """
        (u0, u1), (v0, v1) = self.domain
        bu, bv = self.breakpoints()
        us = _extent_parameters(u0, u1, bu, EXTENT_SAMPLES)
        vs = _extent_parameters(v0, v1, bv, EXTENT_SAMPLES)
        step = max(1, _EXTENT_BLOCK // vs.size)          # rows per block: memory stays bounded
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for i in range(0, us.size, step):
            q = self._grid(us[i:i + step], vs).reshape(-1, 3)
            lo, hi = np.minimum(lo, q.min(axis=0)), np.maximum(hi, q.max(axis=0))
        return _diagonal(lo, hi)

    # -- parameter handling ----------------------------------------------
    def _params(self, u: Any, v: Any) -> tuple[FloatArray, FloatArray]:
        (u0, u1), (v0, v1) = self.domain
        nu, nv = self.param_names
        uu = V.parameter(nu, u, u0, u1, slack=DEFAULT_TOLERANCES.parameter)
        vv = V.parameter(nv, v, v0, v1, slack=DEFAULT_TOLERANCES.parameter)
        try:
            ub, vb = np.broadcast_arrays(uu, vv)
        except ValueError:
            raise ValueError(f"{nu}, {nv}: shapes {uu.shape} and {vv.shape} do not broadcast") from None
        return ub, vb

    def _grid_params(self, us: Any, vs: Any) -> tuple[FloatArray, FloatArray]:
        (u0, u1), (v0, v1) = self.domain
        nu, nv = self.param_names
        uu = V.parameter(nu, us, u0, u1, slack=DEFAULT_TOLERANCES.parameter)
        vv = V.parameter(nv, vs, v0, v1, slack=DEFAULT_TOLERANCES.parameter)
        if uu.ndim != 1 or vv.ndim != 1:
            raise ValueError(f"{nu}, {nv}: grid expects 1-D parameter arrays, got shapes {uu.shape} and {vv.shape}")
        return uu, vv

    # -- hooks -----------------------------------------------------------
    def _evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        raise NotImplementedError

    def _derivatives(self, u: FloatArray, v: FloatArray) -> Derivatives:
        raise NotImplementedError

    def _grid(self, us: FloatArray, vs: FloatArray) -> FloatArray:
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        return self._evaluate(uu, vv)

    def _grid_derivatives(self, us: FloatArray, vs: FloatArray) -> Derivatives:
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        return self._derivatives(uu, vv)


class TransformedSurface(Surface):
    """``base`` moved by the affine matrix ``matrix``: Q'(u, v) = [Q(u, v) 1] @ M."""

    def __init__(self, base: Surface, matrix: Any) -> None:
        if not isinstance(base, Surface):
            raise ValueError(f"base: expected a parasurf Surface, got {type(base).__name__}")
        self.base = base
        self.matrix = V.matrix4("matrix", matrix)
        self.param_names = base.param_names

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return self.base.domain

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        return self.base.breakpoints()

    def _evaluate(self, u: FloatArray, v: FloatArray) -> FloatArray:
        return apply_points(self.base._evaluate(u, v), self.matrix)

    def _grid(self, us: FloatArray, vs: FloatArray) -> FloatArray:
        return apply_points(self.base._grid(us, vs), self.matrix)

    def _derivatives(self, u: FloatArray, v: FloatArray) -> Derivatives:
        return Derivatives(*(apply_vectors(d, self.matrix) for d in self.base._derivatives(u, v)))

    def _grid_derivatives(self, us: FloatArray, vs: FloatArray) -> Derivatives:
        return Derivatives(*(apply_vectors(d, self.matrix) for d in self.base._grid_derivatives(us, vs)))

    def transform(self, m: Any) -> Surface:
        return TransformedSurface(self.base, self.matrix @ V.matrix4("m", m))

    def __repr__(self) -> str:
        return f"TransformedSurface({self.base!r}, matrix=...)"


def extent(shape: Curve | Surface) -> float:
    """The part size of a curve or surface: its bounding-box diagonal (:meth:`Surface.extent`).

    Parameters
    ----------
    shape : Curve or Surface

    Returns
    -------
    float

    Examples
    --------
    >>> from parasurf.analytic.surfaces.ruled import Bilinear
    >>> extent(Bilinear([0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0])) == 2 ** 0.5
    True
    """
    if not isinstance(shape, Curve | Surface):
        raise ValueError(f"shape: expected a parasurf Curve or Surface, got {type(shape).__name__}")
    return shape.extent()
