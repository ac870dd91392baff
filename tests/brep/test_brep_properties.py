"""Property tests: exact constructions reproduce the analytic surfaces at arbitrary parameters."""
import numpy as np
from brep_helpers import geom_surfaces, xyz
from hypothesis import given, settings
from hypothesis import strategies as st

import parasurf as ps
from parasurf.brep import build


@st.composite
def bspline_surfaces(draw):
    n = draw(st.integers(3, 6))
    m = draw(st.integers(3, 6))
    pu = draw(st.integers(1, min(3, n - 1)))
    pv = draw(st.integers(1, min(3, m - 1)))
    seed = draw(st.integers(0, 2 ** 31 - 1))
    rng = np.random.default_rng(seed)
    iu, iv = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    net = rng.normal(size=(n, m, 3)) + 2.0 * np.stack([iu, iv, np.zeros((n, m))], -1)

    def knots(count, p):
        inner = np.sort(rng.uniform(0.1, 0.9, count - p - 1))
        return np.r_[[0.0] * (p + 1), inner, [1.0] * (p + 1)]

    weights = rng.uniform(0.3, 3.0, (n, m)) if draw(st.booleans()) else None
    return ps.BSplineSurface(net, pu, pv, knots_u=knots(n, pu), knots_v=knots(m, pv), weights=weights), seed


@settings(max_examples=25, deadline=None)
@given(bspline_surfaces())
def test_bspline_surface_brep_equals_the_analytic_surface(case):
    s, seed = case
    b = build(s)
    assert b.exact
    (g,) = geom_surfaces(b.shape)
    uv = np.random.default_rng(seed + 1).uniform(0.0, 1.0, (16, 2))
    q = s.evaluate(uv[:, 0], uv[:, 1])
    fp = b.face_param(uv[:, 0], uv[:, 1])
    got = np.array([xyz(g.Value(float(u), float(v))) for u, v in fp])
    scale = float(np.max(np.abs(q))) + 1.0
    np.testing.assert_allclose(got, q, atol=1e-12 * scale)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.tuples(st.floats(0.2, 3.0), st.floats(0.2, 3.0)), min_size=4, max_size=7),
       st.integers(2, 3))
def test_revolved_bspline_profile_passes_through_analytic_points(pts, degree):
    from brep_helpers import max_distance
    p = np.array([[i * 1.0 + x * 0.3, y, 0.0] for i, (x, y) in enumerate(pts)])
    s = ps.Revolution(ps.BSplineCurve(p, degree=degree))
    b = build(s)
    (t0, t1), (f0, f1) = s.domain
    tt, ff = np.meshgrid(np.linspace(t0, t1, 4), np.linspace(f0, f1, 5), indexing="ij")
    assert max_distance(b.shape, s.evaluate(tt, ff)) < 1e-9 * float(np.max(np.abs(p)) + 1)
