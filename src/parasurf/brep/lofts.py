"""Lofts and ruled surfaces between curves as B-rep, one face per smooth piece.

Both are Q(u, w) = sum_i L_i(u) S_i(w) (:class:`~parasurf.analytic.surfaces.loft.Loft`; a
:class:`~parasurf.analytic.surfaces.ruled.Ruled` surface is the case N = 2, degree 1): exact
in u for any sections, since L_i is a B-spline combination, L(u) = N(u) A^-1. So:

* sections with one exact B-spline form in the same parametrisation (polynomial ones, or
  ellipses over equal ranges), brought to one degree and knot vector: the surface is the
  B-spline whose u-rows are A^-1 times the sections' pole rows -- exact;
* otherwise each w-span (split at every section's breakpoints: a polygon's corners, knots) is
  built from the sections fitted in w with one knot vector (:func:`parasurf.brep.fit.fit_curves`),
  combined the same way; the deviation is at most the Lebesgue constant max sum |L_i| (1 when
  ruled) times the sections' fit error, which the fit is asked for accordingly.

A rectangle ruled to a circle is the second kind: the circle is cut at the parameters that
match the rectangle's corners and each side is ruled to its arc. Ruled lofts get one face per
pair of neighbouring sections. Closed planar end sections cap the loft into a solid.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
from OCP.Geom import Geom_BSplineSurface

from ..analytic.surfaces.loft import Loft
from ..kernel import convert, guard
from . import curves, fit, make, sheet, sweeps
from .registry import Built, Request, Target, closes, construction

__all__ = ["Sections", "loft_patches"]


@dataclass(frozen=True)
class Sections:
    """What the B-rep of a loft needs: the sections, the u-basis (knots, degree) and A^-1."""

    curves: tuple
    knots: np.ndarray
    degree: int
    cardinal: np.ndarray
    ruled: bool

    @classmethod
    def of_loft(cls, loft: Loft) -> Sections:
        return cls(loft.sections, np.asarray(loft.knots), loft.degree, loft._cardinal, loft.ruled)

    @classmethod
    def pair(cls, c0, c1) -> Sections:
        """The two curves of a ruled surface (Eq. 6-43) as a two-section ruled loft."""
        return cls((c0, c1), np.array([0.0, 0.0, 1.0, 1.0]), 1, np.eye(2), True)

    @property
    def span(self) -> float:
        return float(len(self.curves) - 1)

    def lebesgue(self) -> float:
        """max over u of sum |L_i(u)| (1 for degree 1): how far section errors can grow in the loft."""
        from ..analytic.basis import bspline_basis
        n = bspline_basis(self.knots, self.degree, np.linspace(0.0, self.span, 1001))[0]
        return float(np.abs(n @ self.cardinal).sum(axis=1).max())

    def family(self, w: np.ndarray):
        """(points, d/dw) of every section at w in [0, 1]: each (len(w), N, 3)."""
        pts, der = [], []
        for c in self.curves:
            (a, b) = c.domain
            t = np.clip(a + (b - a) * w, a, b)
            pts.append(c.evaluate(t))
            der.append((b - a) * c.derivative(t))
        return np.stack(pts, axis=1), np.stack(der, axis=1)

    def cuts(self, size: float) -> np.ndarray:
        """Every section's breakpoints mapped onto [0, 1] (corners, knots: within a span each section is
        smooth, so a fit converges at its full order), ends included; the middle too for closed
        sections without any (a face closing on itself, see :mod:`.profiles`)."""
        inner = [(np.asarray(c.breakpoints()) - c.domain[0]) / (c.domain[1] - c.domain[0]) for c in self.curves]
        w = np.unique(np.r_[0.0, 1.0, np.concatenate(inner)])
        w = w[np.r_[True, np.diff(w) > 1e-12]]
        if len(w) == 2 and all(curves.is_closed(c, 1e-9 * size) for c in self.curves):
            w = np.array([0.0, 0.5, 1.0])
        return w

    def u_ranges(self) -> list[tuple[float, float]]:
        """One range per pair of neighbours when ruled, else the whole of u."""
        if self.ruled:
            return [(float(i), float(i + 1)) for i in range(len(self.curves) - 1)]
        return [(0.0, self.span)]


def _surface(sections: Sections, rows: np.ndarray, weights, knots_w: np.ndarray, degree_w: int):
    """Geom_BSplineSurface with u-rows A^-1 rows ((N, n, 3) section poles), w-knots ``knots_w``."""
    net = np.tensordot(sections.cardinal, rows, axes=(1, 0))  # control rows C = A^-1 S solve A C = S
    uk, um = convert.knots_and_mults(sections.knots)
    wk, wm = convert.knots_and_mults(knots_w)
    args = (convert.array1_real(uk), convert.array1_real(wk), convert.array1_int(um), convert.array1_int(wm),
            int(sections.degree), int(degree_w))
    with guard.kernel("Geom_BSplineSurface (loft)"):
        if weights is None:
            return Geom_BSplineSurface(convert.array2_pnt(net), *args)
        w = np.repeat(np.asarray(weights, dtype=np.float64)[None, :], net.shape[0], axis=0)
        return Geom_BSplineSurface(convert.array2_pnt(net), convert.array2_real(w), *args)


def _exact_rows(sections: Sections):
    """(pole rows (N, n, 3), weights or None, w-knots, degree, identity) of sections with one exact
    B-spline form in w, or None (different parametrisations, or different weights)."""
    maybe = [curves.rational_spline(c) for c in sections.curves]
    if any(f is None for f in maybe):
        return None
    found = cast("list[tuple[curves.Spline, tuple]]", maybe)  # none is None (checked above)
    if len({f[1] for f in found}) != 1:
        return None
    geoms = sheet.compatible([f[0].reparametrized(0.0, 1.0).geom() for f in found])
    read = [sheet.read_curve(g) for g in geoms]
    rational = any(f[0].weights is not None for f in found)
    if rational and not all(np.allclose(r[1], read[0][1], rtol=1e-14, atol=0.0) for r in read):
        return None
    rows = np.stack([r[0] for r in read])
    return rows, (read[0][1] if rational else None), read[0][2], read[0][3], found[0][1] == ("own",)


def _exact_patches(sections: Sections, found, size: float) -> list:
    rows, weights, knots, degree, own = found
    g = _surface(sections, rows, weights, knots, degree)
    closed = all(curves.is_closed(c, 1e-9 * size) for c in sections.curves)
    vb = sheet.c0_breaks(g, closed)
    return [sheet.Patch(u, (float(a), float(b)), g, identity=own, bounds=(*u, float(a), float(b)))
            for a, b in zip(vb[:-1], vb[1:]) for u in sections.u_ranges()]


def _fitted_patches(sections: Sections, request: Request, target: Target) -> tuple[list, float, float]:
    """Patches of the sections fitted per smooth w-piece; (patches, largest deviation bound, seconds)."""
    grow = sections.lebesgue()
    cuts = sections.cuts(request.size)
    _, slopes = sections.family(np.linspace(0.0, 1.0, 33))
    tol = target.tight
    assert tol is not None  # set by Target.__post_init__
    slope_tol = target.angle * float(np.min(np.linalg.norm(slopes, axis=-1))) / grow
    speed = float(np.min(np.linalg.norm(slopes, axis=-1)))
    patches, worst, seconds = [], 0.0, 0.0
    for a, b in zip(cuts[:-1], cuts[1:]):
        done = fit.fit_curves(sections.family, float(a), float(b), tol=tol / grow, slope_tol=slope_tol or None)
        g = _surface(sections, np.swapaxes(done.coefficients, 0, 1), None, done.knots, done.degree)
        worst, seconds = max(worst, grow * done.deviation), seconds + done.seconds
        turn = grow * done.slope_deviation / max(speed, 1e-300)
        patches += [sheet.Patch(u, (float(a), float(b)), g, exact=False, deviation=grow * done.deviation, angle=turn)
                    for u in sections.u_ranges()]
    return patches, worst, seconds


def loft_patches(sections: Sections, request: Request, target: Target) -> Built:
    """The faces of the loft, exact or fitted (module docstring), as one shell (or one face)."""
    found = _exact_rows(sections)
    if found is not None:
        patches = _exact_patches(sections, found, request.size)
        notes, exact, deviation, seconds, recorded = [], True, 0.0, 0.0, 0.0
    else:
        patches, deviation, seconds = _fitted_patches(sections, request, target)
        exact = False
        recorded = request.record(target, deviation, max(p.angle for p in patches))
        notes = [f"sections without one exact common form: {len(patches)} face(s), each section fitted in w per "
                 f"span (cut at the sections' corners and knots), max deviation {deviation:.3g} <= "
                 f"{target.tight:.3g} (tolerance {recorded:.3g}), {seconds:.2f} s"]
    faces = [p.face() for p in patches]
    shape = faces[0] if len(faces) == 1 else make.sew(faces, max(10 * deviation, 1e-9 * request.size))
    param = None
    if len(faces) == 1 and patches[0].identity:
        from .registry import identity_param
        param = identity_param
    return Built(shape, exact, 0.0 if exact else float(recorded), "loft", param, notes, patches=patches,
                 fit_seconds=seconds)


def capped(b: Built, sections: Sections, size: float) -> Built:
    """Close a loft between closed planar end sections with planar caps (its edges at u = 0 and the end)."""
    assert b.patches is not None  # b is from loft_patches, which always gives its patches
    first = [p for p in b.patches if p.u[0] == 0.0]
    last = [p for p in b.patches if p.u[1] == sections.span]
    faces = [p.face() for p in b.patches] + [sheet.cap(first, 0, 0), sheet.cap(last, 0, 1)]
    shell = make.sew(faces, max(1e-9 * size, 10 * b.tolerance))
    b.shape = make.solid_from_shell(shell)
    b.face_param = None
    b.notes.append("closed sections: capped with planar faces into a solid")
    return b


@closes.register
def _(surface: Loft, size: float) -> tuple[bool, str]:
    if not surface.closed:
        return False, "its sections are not closed curves"
    ends = [surface.sections[0], surface.sections[-1]]
    if not all(sweeps.planar(c.evaluate(np.linspace(*c.domain, 65)), size) for c in ends):
        return False, "its closed end sections are not planar, so they cannot be capped with planar faces"
    return True, ""


@construction(Loft)
def build(surface: Loft, request: Request, make_solid: bool) -> Built:
    """A loft's faces (:func:`loft_patches`), capped into a solid when its end sections close."""
    sections = Sections.of_loft(surface)
    target = request.target(sweeps.section_scale(surface.sections[0]) if make_solid else None)
    b = loft_patches(sections, request, target)
    b.kind = "loft-ruled" if surface.ruled else "loft"
    return capped(b, sections, request.size) if make_solid else b
