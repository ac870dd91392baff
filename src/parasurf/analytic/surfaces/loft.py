"""Lofts through N >= 2 section curves: ruled between neighbours (Eq. 6-43), or one smooth B-spline through all.

:class:`Loft` joins the sections S_0 .. S_{N-1} in the loft parameter u in [0, N - 1], section i
at u = i:

    Q(u, w) = sum_i L_i(u) S_i(w),

with L_i the cardinal functions of B-spline interpolation at u = 0, 1, ..., N - 1 (L_i(k) = 1 for
k = i, else 0), so that Q(i, w) = S_i(w). ``ruled=True`` takes degree 1: L_i is the hat function
on [i - 1, i + 1] and each span is the ruled surface of Eq. 6-43 between neighbouring sections.
``ruled=False`` takes degree min(3, N - 1) with de Boor's averaged knots (Eq. 5-84's clamped
ends), a surface C2 across the inner sections (C^(N-2) for N < 4).

How sections correspond: at the same parameter. w in [0, 1] maps linearly onto each section's
own domain, as in :class:`~parasurf.analytic.surfaces.ruled.Ruled`, so the rulings (and the
u-lines of a smooth loft) join the points of equal relative parameter; closed sections should
start at corresponding points. Sections must be all closed or all open: a loft from a closed
curve to an open one has no consistent correspondence and is refused.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._types import FloatArray
from ..base import Curve, Derivatives, Surface
from ..basis import bspline_basis
from ..quadrature import interior_breaks

__all__ = ["Loft"]


def _averaged_knots(n: int, degree: int) -> FloatArray:
    """Clamped knot vector of interpolation at u = 0 .. n - 1 with interior knots averaged (de Boor)."""
    u = np.arange(n, dtype=np.float64)
    inner = [float(np.mean(u[j:j + degree])) for j in range(1, n - degree)]
    return np.asarray(np.r_[[0.0] * (degree + 1), inner, [float(n - 1)] * (degree + 1)], dtype=np.float64)


def _closed(curve: Curve) -> bool:
    lo, hi = curve.domain
    ends = curve.evaluate(np.array([lo, hi]))
    return bool(np.linalg.norm(ends[1] - ends[0]) <= 1e-9 * max(curve.extent(), 1e-300))


class Loft(Surface):
    """Loft through section curves (module docstring): ruled between neighbours or one smooth B-spline.

    Parameters
    ----------
    sections : sequence of Curve
        S_0 .. S_{N-1}, N >= 2, all closed or all open, each with exact second derivatives.
        w in [0, 1] maps linearly onto each one's domain (the same parameter corresponds).
    ruled : bool
        True: ruled spans between neighbouring sections (Eq. 6-43); False: one interpolating
        B-spline in u of degree min(3, N - 1).

    Attributes
    ----------
    sections : tuple of Curve
    ruled : bool
    degree : int
        Degree in u: 1 when ruled.
    knots : (N + degree + 1,) ndarray
        Knot vector in u (integers when ruled).
    closed : bool
        The sections are closed curves.

    Examples
    --------
    >>> from parasurf.analytic.curves import Ellipse
    >>> loft = Loft([Ellipse(2, 2), Ellipse(1, 1, center=(0, 0, 1)), Ellipse(2, 2, center=(0, 0, 2))])
    >>> loft.degree, loft.domain
    (2, ((0.0, 2.0), (0.0, 1.0)))
    >>> bool(abs(loft.evaluate(1.0, 0.25) - [0.0, 1.0, 1.0]).max() < 1e-15)
    True
    """

    param_names = ("u", "w")

    def __init__(self, sections: Sequence[Curve], ruled: bool = True) -> None:
        if isinstance(sections, Curve) or not isinstance(sections, Sequence):
            raise ValueError(f"sections: expected a sequence of at least 2 parasurf Curves, got "
                             f"{type(sections).__name__}")
        if len(sections) < 2:
            raise ValueError(f"sections: expected at least 2 section curves, got {len(sections)}")
        for i, c in enumerate(sections):
            if not isinstance(c, Curve):
                raise ValueError(f"sections: expected parasurf Curves, got {type(c).__name__} at index {i}")
            if c.max_derivative < 2:
                raise ValueError(f"sections: expected curves with exact second derivatives, got max_derivative = "
                                 f"{c.max_derivative} at index {i}")
        if not isinstance(ruled, bool | np.bool_):
            raise ValueError(f"ruled: expected True or False, got {ruled!r}")
        closed = [_closed(c) for c in sections]
        if len(set(closed)) > 1:
            which = ", ".join(str(i) for i, c in enumerate(closed) if c)
            raise ValueError(f"sections: expected all closed or all open curves (sections correspond at the same "
                             f"parameter), got closed sections {which} among open ones")
        self.sections = tuple(sections)
        self.ruled = bool(ruled)
        self.closed = closed[0]
        n = len(self.sections)
        self.degree = 1 if self.ruled else min(3, n - 1)
        self.knots = _averaged_knots(n, self.degree)
        self.knots.setflags(write=False)
        interp = bspline_basis(self.knots, self.degree, np.arange(n, dtype=np.float64))[0]
        self._cardinal = np.linalg.inv(interp)     # N(u) @ this = the cardinal functions L(u)
        self._map = [(float(c.domain[0]), float(c.domain[1] - c.domain[0])) for c in self.sections]

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return ((0.0, float(len(self.sections) - 1)), (0.0, 1.0))

    def breakpoints(self) -> tuple[FloatArray, FloatArray]:
        """The inner knots in u (the inner sections when ruled: C0 there); in w every section's
        breakpoints mapped onto [0, 1]."""
        n = len(self.sections)
        bw = [(c.breakpoints() - a) / length for c, (a, length) in zip(self.sections, self._map)]
        return interior_breaks(self.knots, 0.0, n - 1.0), interior_breaks(np.concatenate(bw), 0.0, 1.0)

    def cardinal(self, u: FloatArray) -> FloatArray:
        """L_i(u) and its first two derivatives, (3, len(u), N), u flat."""
        n = bspline_basis(self.knots, self.degree, np.clip(u, 0.0, len(self.sections) - 1.0), derivatives=2)
        return n @ self._cardinal

    def _section_jets(self, w: FloatArray) -> FloatArray:
        """S_i(w), dS_i/dw, d2S_i/dw2 for every section, (3, N, len(w), 3), w flat."""
        out = []
        for c, (a, length) in zip(self.sections, self._map):
            t = np.clip(a + length * w, *c.domain)
            out.append([c._evaluate(t), length * c._derivative(t, 1), length * length * c._derivative(t, 2)])
        jets: FloatArray = np.asarray(out, dtype=np.float64).transpose(1, 0, 2, 3)
        return jets

    def _pairs(self, u: FloatArray, w: FloatArray) -> Derivatives:
        """The derivatives at matching flat (u, w): each (len(u), 3)."""
        lu, sw = self.cardinal(u), self._section_jets(w)

        def comb(i: int, j: int) -> FloatArray:
            return np.asarray(np.einsum("ni,ink->nk", lu[i], sw[j]))
        return Derivatives(comb(1, 0), comb(0, 1), comb(2, 0), comb(1, 1), comb(0, 2))

    def _evaluate(self, u: FloatArray, w: FloatArray) -> FloatArray:
        lu = self.cardinal(u.ravel())[0]
        sw = self._section_jets(w.ravel())[0]
        return np.asarray(np.einsum("ni,ink->nk", lu, sw), dtype=np.float64).reshape(u.shape + (3,))

    def _derivatives(self, u: FloatArray, w: FloatArray) -> Derivatives:
        d = self._pairs(u.ravel(), w.ravel())
        return Derivatives(*(x.reshape(u.shape + (3,)) for x in d))

    def _grid(self, us: FloatArray, ws: FloatArray) -> FloatArray:
        return np.asarray(np.einsum("ui,iwk->uwk", self.cardinal(us)[0], self._section_jets(ws)[0]), dtype=np.float64)

    def _grid_derivatives(self, us: FloatArray, ws: FloatArray) -> Derivatives:
        lu, sw = self.cardinal(us), self._section_jets(ws)

        def comb(i: int, j: int) -> FloatArray:
            return np.asarray(np.einsum("ui,iwk->uwk", lu[i], sw[j]))
        return Derivatives(comb(1, 0), comb(0, 1), comb(2, 0), comb(1, 1), comb(0, 2))

    def __repr__(self) -> str:
        return f"Loft({len(self.sections)} sections, ruled={self.ruled}, degree={self.degree})"
