"""The mug of Fig. 6-10 (footnote to Sec. 6-2): a cubic open B-spline of 25 vertices revolved about y.

Checks: the polygon is the footnote's; the profile is the k = 4 open uniform B-spline (against a
naive de Boor written here); it starts and ends on the axis, stays at x >= 0 and does not intersect
itself (segment-segment test on a dense sampling), its walls have positive thickness; the solid's
volume by Pappus, |closed integral of pi x^2 dy|, and the surface area, each by two independent
quadratures.

Findings on the printed vertices (no erratum): the polygon gives a simple, physical profile, so it
is used as printed. [1.598 -0.288] makes a flared foot whose lowest point lies at y = -0.017, i.e. on
the plane y = 0 (table) to within 0.02; the doubled [0.302 0.684] sharpens the outside bottom corner
like the nearly doubled [0.281 0.882], [0.278 0.891] inside. Measured: volume of the clay
6.4143526875367, area (inside + outside + foot) 76.371677765538, thinnest wall 0.1325, capacity
(cavity below the rim's top plane) 15.6762, i.e. 257 ml if the sketch was in inches.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

from parasurf.analytic.surfaces.mug import MUG_DEGREE, MUG_VERTICES, mug, mug_profile
from parasurf.analytic.surfaces.revolution import Revolution

FOOTNOTE = ("[0 0.684], [0.302 0.684], [0.302 0.684], [1.598 -0.288], [1.088 0.405], [0.374 0.773], "
            "[0.848 0.993], [1.232 1.446], [1.451 1.875], [1.502 2.631], [1.448 3.308], [1.226 4.076], "
            "[1.397 4.449], [1.398 4.592], [1.268 4.572], [1.241 4.485], [1.109 4.170], [1.214 3.669], "
            "[1.313 2.889], [1.310 2.280], [1.172 1.575], [0.629 1.119], [0.281 0.882], [0.278 0.891], "
            "[0 0.897]")
PRINTED = np.array([[float(a), float(b)] for a, b in re.findall(r"\[(\S+) (\S+)\]", FOOTNOTE)])


def de_boor_reference(ctrl, k, t):
    """Naive Cox-de Boor B-spline of order k with the text's open uniform integer knots (Eq. 5-84)."""
    n = len(ctrl)
    knots = np.concatenate([np.zeros(k), np.arange(1, n - k + 1), np.full(k, n - k + 1)]).astype(float)
    t = np.atleast_1d(np.asarray(t, float))
    last = n - k + 1
    # order 1: indicator of [x_i, x_{i+1}), the right end belongs to the last non-empty span
    nb = np.array([((knots[i] <= t) & (t < knots[i + 1])) | ((t == last) & (knots[i] < last) & (knots[i + 1] == last))
                   for i in range(len(knots) - 1)], float)
    for kk in range(2, k + 1):
        new = np.zeros((len(knots) - kk, len(t)))
        for i in range(len(knots) - kk):
            d1 = knots[i + kk - 1] - knots[i]
            d2 = knots[i + kk] - knots[i + 1]
            a = (t - knots[i]) / d1 * nb[i] if d1 > 0 else 0.0
            b = (knots[i + kk] - t) / d2 * nb[i + 1] if d2 > 0 else 0.0
            new[i] = a + b
        nb = new
    return nb.T @ ctrl


def hodograph(ctrl, k):
    """Control points of P'(t): (k - 1)(B_{i+1} - B_i) / (x_{i+k} - x_{i+1}), an order k - 1 B-spline whose
    open uniform knots are the original ones without their first and last entries."""
    n = len(ctrl)
    knots = np.concatenate([np.zeros(k), np.arange(1, n - k + 1), np.full(k, n - k + 1)]).astype(float)
    i = np.arange(n - 1)
    return (k - 1) * np.diff(ctrl, axis=0) / (knots[i + k] - knots[i + 1])[:, None]


def sample(n_per_span=100):
    c = mug_profile()
    t = np.linspace(*c.domain, int(c.domain[1]) * n_per_span + 1)
    return t, c.evaluate(t)[:, :2]


def proper_crossings(p):
    """Index pairs (i, j), j > i + 1, of polyline segments p[i]p[i+1] and p[j]p[j+1] that cross.

    Orientation test, vectorized over j and chunked over i (to bound memory).
    """
    a, b = p[:-1], p[1:]
    n = len(a)

    def orient(o, q, r):
        return (q[..., 0] - o[..., 0]) * (r[..., 1] - o[..., 1]) - (q[..., 1] - o[..., 1]) * (r[..., 0] - o[..., 0])

    hits = []
    for start in range(0, n, 256):
        i = np.arange(start, min(start + 256, n))[:, None]
        j = np.arange(n)[None, :]
        ai, bi, aj, bj = a[i[:, 0]][:, None], b[i[:, 0]][:, None], a[None], b[None]
        o1, o2 = orient(ai, bi, aj), orient(ai, bi, bj)
        o3, o4 = orient(aj, bj, ai), orient(aj, bj, bi)
        cross = (o1 * o2 < 0) & (o3 * o4 < 0) & (j > i + 1)
        hits.extend(zip(*(np.nonzero(cross)[0] + start, np.nonzero(cross)[1])))
    return hits


def test_vertices_are_the_footnotes():
    assert PRINTED.shape == (25, 2)
    assert MUG_VERTICES.shape == (25, 2)
    np.testing.assert_array_equal(MUG_VERTICES, PRINTED)
    assert not MUG_VERTICES.flags.writeable
    assert MUG_DEGREE == 3  # order k = 4


def test_profile_is_the_open_uniform_cubic_bspline():
    c = mug_profile()
    assert c.domain == (0.0, 22.0)  # n + 1 - k + 1 = 25 - 4 + 1
    t = np.linspace(0, 22, 89)
    ref = de_boor_reference(PRINTED, 4, t)
    np.testing.assert_allclose(c.evaluate(t)[:, :2], ref, rtol=0, atol=1e-14)
    np.testing.assert_allclose(c.evaluate(t)[:, 2], 0.0, atol=0)


def test_starts_and_ends_on_the_axis():
    c = mug_profile()
    np.testing.assert_allclose(c.evaluate(0.0), [0.0, 0.684, 0.0], atol=1e-15)
    np.testing.assert_allclose(c.evaluate(22.0), [0.0, 0.897, 0.0], atol=1e-15)
    # end tangents along the first and last polygon legs (open B-spline, Eq. 5-83), pointing off the axis
    d0, d1 = c.derivative(0.0), c.derivative(22.0)
    np.testing.assert_allclose(d0 / np.linalg.norm(d0), [1, 0, 0], atol=1e-15)
    leg = np.append(PRINTED[24] - PRINTED[23], 0.0)
    np.testing.assert_allclose(d1 / np.linalg.norm(d1), leg / np.linalg.norm(leg), atol=1e-15)


def test_profile_stays_off_the_negative_side():
    _, p = sample()
    assert p[:, 0].min() >= 0.0
    assert np.all(p[1:-1, 0] > 0.0)  # touches the axis only at its two ends


def test_crossing_detector_detects_crossings():
    bowtie = np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)
    assert proper_crossings(bowtie) == [(0, 2)]
    # a mug profile with vertex 5 dragged across the inside wall does cross itself
    bad = PRINTED.copy()
    bad[5] = [0.374, 1.6]
    from parasurf.analytic.splines import BSplineCurve
    t = np.linspace(0, 22, 2201)
    assert len(proper_crossings(BSplineCurve(bad).evaluate(t)[:, :2])) > 0


def test_profile_does_not_intersect_itself():
    _, p = sample()
    assert proper_crossings(p) == []


def _branches(t, p):
    top = int(np.argmax(p[:, 1]))
    return top, p[:top], p[top:]


def test_wall_thickness_and_foot():
    t, p = sample(60)
    top, outer, inner = _branches(t, p)
    assert p[top, 1] == pytest.approx(4.5775, abs=1e-3)  # rim
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    away = np.abs(s - s[top]) > 0.3  # leave out the rounded rim itself
    o = p[:top][away[:top]]
    i = p[top:][away[top:]]
    gap = np.sqrt(((o[:, None, :] - i[None, :, :]) ** 2).sum(-1)).min()
    assert gap == pytest.approx(0.1325, abs=2e-3)  # the thinnest wall, upper body
    foot = int(np.argmin(p[:, 1]))
    assert p[foot, 1] == pytest.approx(-0.0166, abs=1e-3)  # the foot stands on y = 0 to within 0.02
    assert p[foot, 0] == pytest.approx(1.325, abs=2e-3)
    lower, upper = p[:foot][np.abs(s[:foot] - s[foot]) > 0.3], p[foot:top][np.abs(s[foot:top] - s[foot]) > 0.3]
    fin = np.sqrt(((lower[:, None, :] - upper[None, :, :]) ** 2).sum(-1)).min()
    assert fin > 0.15


def _span_rule(n_sub, n_gauss):
    x, w = np.polynomial.legendre.leggauss(n_gauss)
    edges = np.linspace(0.0, 22.0, 22 * n_sub + 1)  # knot spans (and sub-spans): the integrand is smooth inside
    a, b = edges[:-1, None], edges[1:, None]
    return (a + 0.5 * (b - a) * (x + 1)).ravel(), (0.5 * (b - a) * w).ravel()


def test_volume_by_pappus():
    # on each knot span x(t)^2 y'(t) is a polynomial of degree 8: 5-point Gauss-Legendre is exact
    t, w = _span_rule(1, 5)
    p = de_boor_reference(PRINTED, 4, t)
    dp = de_boor_reference(hodograph(PRINTED, 4), 3, t)
    v_ref = abs(np.pi * np.sum(w * p[:, 0] ** 2 * dp[:, 1]))
    c = mug_profile()
    t, w = _span_rule(1, 8)
    v = abs(np.pi * np.sum(w * c.evaluate(t)[:, 0] ** 2 * c.derivative(t)[:, 1]))
    assert v == pytest.approx(v_ref, rel=1e-13)
    np.testing.assert_allclose(c.derivative(t)[:, :2], de_boor_reference(hodograph(PRINTED, 4), 3, t), atol=1e-13)
    assert v == pytest.approx(6.4143526875367, rel=1e-12)
    # divergence theorem on the revolved surface: V = |(1/3) int int Q . (Q_t x Q_phi) dt dphi|
    s = mug()
    tg, wt = _span_rule(1, 8)
    xg, wg = np.polynomial.legendre.leggauss(8)
    phis = np.pi * (xg + 1)
    d = s.grid_derivatives(tg, phis)
    integrand = (s.grid(tg, phis) * np.cross(d.Qu, d.Qv)).sum(-1)
    v_div = abs(wt @ integrand @ (np.pi * wg)) / 3.0
    assert v_div == pytest.approx(v, rel=1e-12)


def test_capacity():
    """Cavity volume below the plane of the rim's top: pi |int x^2 dy| along the inside branch only
    (the closing axis segment and the horizontal lid add nothing: x = 0 resp. dy = 0)."""
    # rim top: y' = 0 on the span [12, 13]; bisection on the reference hodograph
    hod = hodograph(PRINTED, 4)
    lo, hi = 12.0, 12.8
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if de_boor_reference(hod, 3, mid)[0, 1] > 0 else (lo, mid)
    t_top = 0.5 * (lo + hi)
    x, w = np.polynomial.legendre.leggauss(8)
    edges = np.array([t_top, *range(13, 23)], float)
    a, b = edges[:-1, None], edges[1:, None]
    t = (a + 0.5 * (b - a) * (x + 1)).ravel()
    wt = (0.5 * (b - a) * w).ravel()
    ref = abs(np.pi * np.sum(wt * de_boor_reference(PRINTED, 4, t)[:, 0] ** 2 * de_boor_reference(hod, 3, t)[:, 1]))
    c = mug_profile()
    got = abs(np.pi * np.sum(wt * c.evaluate(t)[:, 0] ** 2 * c.derivative(t)[:, 1]))
    assert got == pytest.approx(ref, rel=1e-13)
    assert got == pytest.approx(15.6762, abs=1e-4)
    assert c.evaluate(t_top)[1] == pytest.approx(4.57748, abs=1e-5)


def test_surface_area_two_ways():
    c = mug_profile()
    # Pappus: A = 2 pi int x |P'| dt; |P'| is not polynomial and the foot turns sharply, so sub-spans
    estimates = []
    for n_sub in (8, 16):
        t, w = _span_rule(n_sub, 16)
        estimates.append(2 * np.pi * np.sum(w * c.evaluate(t)[:, 0] * np.linalg.norm(c.derivative(t), axis=-1)))
    assert estimates[0] == pytest.approx(estimates[1], rel=1e-13)
    # surface quadrature of |Q_t x Q_phi| over the whole (t, phi) domain
    s = mug()
    t, w = _span_rule(16, 16)
    xg, wg = np.polynomial.legendre.leggauss(6)
    d = s.grid_derivatives(t, np.pi * (xg + 1))
    a_surf = float(w @ np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1) @ (np.pi * wg))
    assert a_surf == pytest.approx(estimates[1], rel=1e-12)
    assert a_surf == pytest.approx(76.371677765538, rel=1e-11)


def test_revolution_about_y():
    s = mug()
    assert isinstance(s, Revolution)
    np.testing.assert_allclose(s.axis_direction, [0, 1, 0])
    t = np.linspace(0, 22, 12)
    phi = np.linspace(0, 2 * np.pi, 7)
    p = de_boor_reference(PRINTED, 4, t)
    # right-handed about +y: [x, y, 0] -> [x cos phi, y, -x sin phi]
    expected = np.stack(np.broadcast_arrays(p[:, :1] * np.cos(phi), p[:, 1:2], -p[:, :1] * np.sin(phi)), axis=-1)
    np.testing.assert_allclose(s.grid(t, phi), expected, rtol=0, atol=1e-14)


def test_partial_mug_and_bad_angle():
    s = mug(np.pi)
    assert s.domain == ((0.0, 22.0), (0.0, np.pi))
    for bad in (0.0, -1.0, 7.0, np.nan, "full"):
        with pytest.raises(ValueError, match="^angle:"):
            mug(bad)
