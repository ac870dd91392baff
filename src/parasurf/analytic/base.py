"""Abstract curve and surface types of the analytic layer.

Subclasses implement the private hooks (``_evaluate``, ``_derivative`` for
curves; ``_evaluate``, ``_derivatives`` and optionally ``_grid`` /
``_grid_derivatives`` for surfaces). The public methods validate and broadcast
the parameters once, here, so every subclass gets the same checks and errors.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import _validate as V
from ..tolerances import DEFAULT_TOLERANCES, Tolerances
from .transforms import apply_points, apply_vectors

__all__ = ["Curve", "Surface", "Derivatives", "Tolerances", "TransformedCurve", "TransformedSurface"]




class Derivatives(NamedTuple):
    """Exact partial derivatives of Q(u, v); each field has the shape of the points, (..., 3)."""

    Qu: np.ndarray
    Qv: np.ndarray
    Quu: np.ndarray
    Quv: np.ndarray
    Qvv: np.ndarray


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

    def evaluate(self, t) -> np.ndarray:
        """Points P(t), shape ``t.shape + (3,)``; ``t`` outside ``domain`` raises ``ValueError``."""
        return self._evaluate(self._param(t))

    def __call__(self, t) -> np.ndarray:
        return self.evaluate(t)

    def derivative(self, t, n: int = 1) -> np.ndarray:
        """Exact n-th derivative d^n P / dt^n, shape ``t.shape + (3,)``."""
        n = V.integer("n", n, minimum=1)
        if n > self.max_derivative:
            raise ValueError(f"n: expected a derivative order from 1 to {self.max_derivative}, got {n}")
        return self._derivative(self._param(t), n)

    def transform(self, m) -> "Curve":
        """A new curve moved by the 4x4 matrix ``m`` (row-vector convention, ``[x y z 1] @ m``)."""
        return TransformedCurve(self, m)

    def _param(self, t) -> np.ndarray:
        lo, hi = self.domain
        return V.parameter("t", t, lo, hi, slack=DEFAULT_TOLERANCES.parameter)

    def _evaluate(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _derivative(self, t: np.ndarray, n: int) -> np.ndarray:
        raise NotImplementedError


class TransformedCurve(Curve):
    """``base`` moved by the affine matrix ``matrix``: P'(t) = [P(t) 1] @ M."""

    def __init__(self, base: Curve, matrix):
        if not isinstance(base, Curve):
            raise ValueError(f"base: expected a parasurf Curve, got {type(base).__name__}")
        self.base = base
        self.matrix = V.matrix4("matrix", matrix)
        self.max_derivative = base.max_derivative

    @property
    def domain(self):
        return self.base.domain

    def _evaluate(self, t):
        return apply_points(self.base._evaluate(t), self.matrix)

    def _derivative(self, t, n):
        return apply_vectors(self.base._derivative(t, n), self.matrix)

    def transform(self, m):
        return TransformedCurve(self.base, self.matrix @ V.matrix4("m", m))

    def __repr__(self):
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
    def evaluate(self, u, v) -> np.ndarray:
        """Points Q(u, v); ``u`` and ``v`` broadcast like numpy; shape ``broadcast + (3,)``."""
        u, v = self._params(u, v)
        return self._evaluate(u, v)

    def __call__(self, u, v) -> np.ndarray:
        return self.evaluate(u, v)

    def grid(self, us, vs) -> np.ndarray:
        """Points on the tensor grid ``us x vs``: shape ``(len(us), len(vs), 3)``."""
        us, vs = self._grid_params(us, vs)
        return self._grid(us, vs)

    def derivatives(self, u, v) -> Derivatives:
        """Exact Q_u, Q_v, Q_uu, Q_uv, Q_vv at broadcast (u, v)."""
        u, v = self._params(u, v)
        return self._derivatives(u, v)

    def grid_derivatives(self, us, vs) -> Derivatives:
        """Exact derivatives on the tensor grid ``us x vs``, each ``(len(us), len(vs), 3)``."""
        us, vs = self._grid_params(us, vs)
        return self._grid_derivatives(us, vs)

    def normal(self, u, v, unit: bool = True) -> np.ndarray:
        """Surface normal n = Q_u x Q_v (Eq. 6-13), normalised when ``unit``.

        At a degenerate point (|n| = 0, e.g. a pole of a sphere) the unit normal is NaN;
        callers that need a value there take the limit themselves.
        """
        d = self.derivatives(u, v)
        n = np.cross(d.Qu, d.Qv)
        if not unit:
            return n
        norm = np.linalg.norm(n, axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(norm > 0, n / np.where(norm > 0, norm, 1.0), np.nan)

    def transform(self, m) -> "Surface":
        """A new surface moved by the 4x4 matrix ``m`` (row-vector convention)."""
        return TransformedSurface(self, m)

    # -- parameter handling ----------------------------------------------
    def _params(self, u, v):
        (u0, u1), (v0, v1) = self.domain
        nu, nv = self.param_names
        u = V.parameter(nu, u, u0, u1, slack=DEFAULT_TOLERANCES.parameter)
        v = V.parameter(nv, v, v0, v1, slack=DEFAULT_TOLERANCES.parameter)
        try:
            return np.broadcast_arrays(u, v)
        except ValueError:
            raise ValueError(f"{nu}, {nv}: shapes {u.shape} and {v.shape} do not broadcast") from None

    def _grid_params(self, us, vs):
        (u0, u1), (v0, v1) = self.domain
        nu, nv = self.param_names
        us = V.parameter(nu, us, u0, u1, slack=DEFAULT_TOLERANCES.parameter)
        vs = V.parameter(nv, vs, v0, v1, slack=DEFAULT_TOLERANCES.parameter)
        if us.ndim != 1 or vs.ndim != 1:
            raise ValueError(f"{nu}, {nv}: grid expects 1-D parameter arrays, got shapes {us.shape} and {vs.shape}")
        return us, vs

    # -- hooks -----------------------------------------------------------
    def _evaluate(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _derivatives(self, u: np.ndarray, v: np.ndarray) -> Derivatives:
        raise NotImplementedError

    def _grid(self, us: np.ndarray, vs: np.ndarray) -> np.ndarray:
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        return self._evaluate(uu, vv)

    def _grid_derivatives(self, us: np.ndarray, vs: np.ndarray) -> Derivatives:
        uu, vv = np.meshgrid(us, vs, indexing="ij")
        return self._derivatives(uu, vv)


class TransformedSurface(Surface):
    """``base`` moved by the affine matrix ``matrix``: Q'(u, v) = [Q(u, v) 1] @ M."""

    def __init__(self, base: Surface, matrix):
        if not isinstance(base, Surface):
            raise ValueError(f"base: expected a parasurf Surface, got {type(base).__name__}")
        self.base = base
        self.matrix = V.matrix4("matrix", matrix)
        self.param_names = base.param_names

    @property
    def domain(self):
        return self.base.domain

    def _evaluate(self, u, v):
        return apply_points(self.base._evaluate(u, v), self.matrix)

    def _grid(self, us, vs):
        return apply_points(self.base._grid(us, vs), self.matrix)

    def _derivatives(self, u, v):
        return Derivatives(*(apply_vectors(d, self.matrix) for d in self.base._derivatives(u, v)))

    def _grid_derivatives(self, us, vs):
        return Derivatives(*(apply_vectors(d, self.matrix) for d in self.base._grid_derivatives(us, vs)))

    def transform(self, m):
        return TransformedSurface(self.base, self.matrix @ V.matrix4("m", m))

    def __repr__(self):
        return f"TransformedSurface({self.base!r}, matrix=...)"
