"""Bézier and B-spline surfaces against per-point de Casteljau / de Boor references written here."""
import numpy as np
import pytest

# ---------------------------------------------------------------------------
# independent references (plain Python, one point at a time)
# ---------------------------------------------------------------------------
from _reference import de_boor, de_casteljau  # noqa: E402
from hypothesis import given, settings
from hypothesis import strategies as st

from parasurf.analytic import transforms as T
from parasurf.analytic.basis import open_uniform_knots
from parasurf.analytic.splines import BSplineCurve
from parasurf.analytic.surfaces import patches as patches_module
from parasurf.analytic.surfaces.patches import BezierSurface, BSplineSurface


def surface_de_boor(net, pu, pv, ku, kv, u, v, weights=None):
    """Tensor de Boor: each row of the net along w, then the resulting column along u."""
    net = np.asarray(net, float)
    if weights is not None:
        net = np.concatenate([net * np.asarray(weights)[..., None], np.asarray(weights)[..., None]], axis=2)
    col = [de_boor(row, pv, kv, v) for row in net]
    h = de_boor(col, pu, ku, u)
    return h if weights is None else h[:3] / h[3]


def fd1(f, x, h):
    return (-f(x - 3 * h) + 9 * f(x - 2 * h) - 45 * f(x - h) + 45 * f(x + h) - 9 * f(x + 2 * h)
            + f(x + 3 * h)) / (60 * h)


def fd2(f, x, h):
    return (2 * f(x - 3 * h) - 27 * f(x - 2 * h) + 270 * f(x - h) - 490 * f(x) + 270 * f(x + h)
            - 27 * f(x + 2 * h) + 2 * f(x + 3 * h)) / (180 * h * h)


def wavy_net(n, m, seed=0):
    """An irregular n x m sheet; the same for the same arguments whatever the test order."""
    rng = np.random.default_rng([n, m, seed])
    g = np.zeros((n, m, 3))
    g[..., 0] = np.linspace(0, 3, n)[:, None] + 0.1 * rng.normal(size=(n, m))
    g[..., 1] = np.linspace(0, 2, m)[None, :] + 0.1 * rng.normal(size=(n, m))
    g[..., 2] = rng.normal(size=(n, m))
    return g


def interior(knots, lo, hi, margin, num):
    cand = np.linspace(lo, hi, num)[1:-1]
    return np.array([x for x in cand if np.min(np.abs(np.asarray(knots) - x)) > margin])


KU = [0, 0, 0, 0, 0.15, 0.4, 0.4, 0.8, 1, 1, 1, 1]      # n = 8, degree 3, a double knot
KV = [0, 0, 0, 0.5, 1.2, 2, 2, 2]                       # m = 5, degree 2

CASES = [
    dict(shape=(6, 5), pu=3, pv=2, ku=None, kv=None),
    dict(shape=(8, 5), pu=3, pv=2, ku=KU, kv=KV),
    dict(shape=(4, 7), pu=1, pv=3, ku=None, kv=None),
    dict(shape=(5, 5), pu=4, pv=4, ku=None, kv=None),        # Bézier special case
    dict(shape=(6, 6), pu=2, pv=3, ku=[0, 1, 2, 3, 4, 5, 6, 7, 8], kv=None),  # unclamped in u
]


def make(case, rational=False):
    net = wavy_net(*case["shape"])
    w = np.random.default_rng([*case["shape"], 7]).uniform(0.4, 2.5, size=case["shape"]) if rational else None
    s = BSplineSurface(net, case["pu"], case["pv"], case["ku"], case["kv"], weights=w)
    return s, net, w


# ---------------------------------------------------------------------------
# values
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("rational", [False, True])
@pytest.mark.parametrize("case", CASES)
def test_bspline_surface_equals_de_boor(case, rational):
    rng = np.random.default_rng(101)
    s, net, w = make(case, rational)
    ku, kv = s.knots_u, s.knots_v
    (u0, u1), (v0, v1) = s.domain
    u = np.concatenate([rng.uniform(u0, u1, 40), ku[case["pu"]:net.shape[0] + 1], [u0, u1, u1]])
    v = np.concatenate([rng.uniform(v0, v1, 40), rng.uniform(v0, v1, net.shape[0] + 1 - case["pu"]), [v1, v0, v1]])
    ref = np.array([surface_de_boor(net, s.degree_u, s.degree_v, ku, kv, a, b, w) for a, b in zip(u, v)])
    np.testing.assert_allclose(s.evaluate(u, v), ref, rtol=0, atol=1e-13)
    # the tensor grid against the same reference
    us, vs = np.linspace(u0, u1, 7), np.linspace(v0, v1, 6)
    ref_g = np.array([[surface_de_boor(net, s.degree_u, s.degree_v, ku, kv, a, b, w) for b in vs] for a in us])
    np.testing.assert_allclose(s.grid(us, vs), ref_g, rtol=0, atol=1e-13)


@pytest.mark.parametrize("shape", [(2, 2), (3, 4), (4, 4), (6, 3)])
def test_bezier_surface_equals_de_casteljau(shape):
    rng = np.random.default_rng(102)
    net = wavy_net(*shape)
    s = BezierSurface(net)
    assert (s.degree_u, s.degree_v) == (shape[0] - 1, shape[1] - 1)
    assert s.domain == ((0.0, 1.0), (0.0, 1.0)) and s.param_names == ("u", "w")
    u, v = rng.uniform(0, 1, 50), rng.uniform(0, 1, 50)
    ref = np.array([de_casteljau([de_casteljau(row, b) for row in net], a) for a, b in zip(u, v)])
    np.testing.assert_allclose(s.evaluate(u, v), ref, rtol=0, atol=1e-13)


def test_bezier_2x2_is_bilinear():
    rng = np.random.default_rng(103)
    p00, p01, p10, p11 = rng.normal(size=(4, 3))
    s = BezierSurface([[p00, p01], [p10, p11]])
    u, w = rng.uniform(0, 1, 20), rng.uniform(0, 1, 20)
    ref = (p00 * ((1 - u) * (1 - w))[:, None] + p01 * ((1 - u) * w)[:, None]
           + p10 * (u * (1 - w))[:, None] + p11 * (u * w)[:, None])
    np.testing.assert_allclose(s.evaluate(u, w), ref, atol=1e-15)
    d = s.derivatives(u, w)
    np.testing.assert_allclose(d.Quv, np.tile(p00 - p01 - p10 + p11, (20, 1)), atol=1e-14)
    np.testing.assert_array_equal(d.Quu, 0.0)


def test_open_surface_interpolates_corners_and_boundaries():
    net = wavy_net(7, 6)
    s = BSplineSurface(net, 3, 2)
    (u0, u1), (v0, v1) = s.domain
    assert s.domain == ((0.0, 4.0), (0.0, 4.0))
    corners = s.evaluate([u0, u0, u1, u1], [v0, v1, v0, v1])
    np.testing.assert_allclose(corners, [net[0, 0], net[0, -1], net[-1, 0], net[-1, -1]], atol=1e-15)
    # the boundary w = v0 is the B-spline curve of the first net column
    c = BSplineCurve(net[:, 0], degree=3)
    t = np.linspace(*c.domain, 23)
    np.testing.assert_allclose(s.evaluate(t, v0), c.evaluate(t), atol=1e-14)
    c2 = BSplineCurve(net[-1], degree=2)
    t2 = np.linspace(*c2.domain, 19)
    np.testing.assert_allclose(s.evaluate(u1, t2), c2.evaluate(t2), atol=1e-14)


def test_many_points_cross_blocks_and_broadcast_shapes():
    rng = np.random.default_rng(105)
    s, net, _ = make(CASES[1])
    (u0, u1), (v0, v1) = s.domain
    n = 2 * patches_module._BLOCK + 17
    u, v = rng.uniform(u0, u1, n), rng.uniform(v0, v1, n)
    out = s.evaluate(u, v)
    idx = rng.choice(n, 40, replace=False)
    ref = np.array([surface_de_boor(net, 3, 2, s.knots_u, s.knots_v, u[i], v[i]) for i in idx])
    np.testing.assert_allclose(out[idx], ref, atol=1e-13)
    assert s.evaluate(np.full((2, 3), u0), v1).shape == (2, 3, 3)
    assert s.evaluate(0.5, 0.5).shape == (3,)
    d = s.derivatives(np.full((4, 1), 0.3), np.linspace(v0, v1, 5))
    assert all(x.shape == (4, 5, 3) for x in d)


def test_fallback_without_span_table(monkeypatch):
    rng = np.random.default_rng(106)
    # large nets skip the per-span-pair table; force that path and compare
    for rational in (False, True):
        s, net, w = make(CASES[1], rational)
        monkeypatch.setattr(patches_module, "_TABLE_LIMIT", 0)
        s2 = BSplineSurface(net, 3, 2, KU, KV, weights=w)
        monkeypatch.undo()
        assert s2._table is None and s._table is not None
        (u0, u1), (v0, v1) = s.domain
        u, v = rng.uniform(u0, u1, 300), rng.uniform(v0, v1, 300)
        np.testing.assert_array_equal(s2.evaluate(u, v), s.evaluate(u, v))
        for a, b in zip(s2.derivatives(u, v), s.derivatives(u, v)):
            np.testing.assert_array_equal(a, b)


# ---------------------------------------------------------------------------
# grid == evaluate
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("rational", [False, True])
@pytest.mark.parametrize("case", CASES[:3])
def test_grid_equals_evaluate_on_meshgrid(case, rational):
    rng = np.random.default_rng(107)
    s, _, _ = make(case, rational)
    (u0, u1), (v0, v1) = s.domain
    us = np.concatenate([[u0], np.sort(rng.uniform(u0, u1, 30)), [u1]])
    vs = np.concatenate([[v0], np.sort(rng.uniform(v0, v1, 25)), [v1]])
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    g = s.grid(us, vs)
    assert g.shape == (32, 27, 3)
    np.testing.assert_allclose(g, s.evaluate(uu, vv), rtol=0, atol=1e-13)
    gd = s.grid_derivatives(us, vs)
    sd = s.derivatives(uu, vv)
    for name, a, b in zip(gd._fields, gd, sd):
        assert a.shape == (32, 27, 3), name
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-11 * np.max(np.abs(b)), err_msg=name)


# ---------------------------------------------------------------------------
# derivatives
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("rational", [False, True])
@pytest.mark.parametrize("case", [CASES[0], CASES[1], CASES[3]])
def test_derivatives_vs_finite_differences(case, rational):
    s, _, _ = make(case, rational)
    (u0, u1), (v0, v1) = s.domain
    h1, h2 = 1e-3 * (u1 - u0), 2.5e-3 * (u1 - u0)
    k1, k2 = 1e-3 * (v1 - v0), 2.5e-3 * (v1 - v0)
    us = interior(s.knots_u, u0, u1, 3.5 * h2, 13)
    vs = interior(s.knots_v, v0, v1, 3.5 * k2, 11)
    uu, vv = (a.ravel() for a in np.meshgrid(us, vs, indexing="ij"))
    d = s.derivatives(uu, vv)
    scale = np.max(np.abs(s.evaluate(uu, vv)))
    ev = s.evaluate
    checks = {
        "Qu": fd1(lambda x: ev(x, vv), uu, h1),
        "Qv": fd1(lambda y: ev(uu, y), vv, k1),
        "Quu": fd2(lambda x: ev(x, vv), uu, h2),
        "Qvv": fd2(lambda y: ev(uu, y), vv, k2),
        "Quv": fd1(lambda y: s.derivatives(uu, y).Qu, vv, k1),
    }
    for name, ref in checks.items():
        got = getattr(d, name)
        np.testing.assert_allclose(got, ref, rtol=0, atol=2e-7 * scale * (1 + np.max(np.abs(ref))), err_msg=name)
    # Quv is symmetric: the u-derivative of Qv equals it as well
    np.testing.assert_allclose(d.Quv, fd1(lambda x: s.derivatives(x, vv).Qv, uu, h1), rtol=0,
                               atol=2e-7 * (1 + np.max(np.abs(d.Quv))))


@pytest.mark.parametrize("r", [1.0, 3.0])
def test_rational_sphere_octant(r):
    rng = np.random.default_rng(109)
    # the quarter circle (x, z) revolved about z by a quarter circle: a sphere octant of radius r
    s2 = np.sqrt(0.5)
    prof = r * np.array([[1, 0], [1, 1], [0, 1.0]])       # (x, z)
    circ = np.array([[1, 0], [1, 1], [0, 1.0]])           # (cos, sin) control polygon
    wq = np.array([1, s2, 1])
    net = np.array([[[p[0] * c[0], p[0] * c[1], p[1]] for c in circ] for p in prof])
    s = BSplineSurface(net, 2, 2, weights=np.outer(wq, wq))
    us = np.linspace(0, 1, 41)
    vs = np.linspace(0, 1, 37)
    q = s.grid(us, vs)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), r, rtol=1e-14, atol=0)
    # |Q|^2 = r^2 differentiated once and twice (away from the pole u = 1, where Q_w = 0)
    d = s.grid_derivatives(us[:-1], vs)
    q = q[:-1]

    def dot(a, b):
        return np.einsum("...i,...i->...", a, b)

    tol = 1e-12 * r * r
    np.testing.assert_allclose(dot(q, d.Qu), 0, atol=tol)
    np.testing.assert_allclose(dot(q, d.Qv), 0, atol=tol)
    np.testing.assert_allclose(dot(q, d.Quu) + dot(d.Qu, d.Qu), 0, atol=tol)
    np.testing.assert_allclose(dot(q, d.Quv) + dot(d.Qu, d.Qv), 0, atol=tol)
    np.testing.assert_allclose(dot(q, d.Qvv) + dot(d.Qv, d.Qv), 0, atol=tol)
    # the unit normal is radial (Eq. 6-13)
    n = s.normal(0.3, 0.6)
    p = s.evaluate(0.3, 0.6)
    np.testing.assert_allclose(np.abs(n @ p) / r, 1.0, atol=1e-14)
    # the same points from the scattered path
    uu, vv = rng.uniform(0, 1, 500), rng.uniform(0, 1, 500)
    np.testing.assert_allclose(np.linalg.norm(s.evaluate(uu, vv), axis=-1), r, rtol=1e-14, atol=0)


# ---------------------------------------------------------------------------
# transforms
# ---------------------------------------------------------------------------
M = T.rotate_about([0.5, -1, 2], [2, 1, -1], 1.1) @ T.scale(1.5, 0.7, 2) @ T.translate(3, 0, -1)


@pytest.mark.parametrize("rational", [False, True])
def test_bspline_surface_transform_exact(rational):
    s, _, _ = make(CASES[1], rational)
    s2 = s.transform(M)
    assert type(s2) is BSplineSurface and s2.is_rational == rational
    assert (s2.degree_u, s2.degree_v) == (s.degree_u, s.degree_v)
    np.testing.assert_array_equal(s2.knots_u, s.knots_u)
    (u0, u1), (v0, v1) = s.domain
    us, vs = np.linspace(u0, u1, 13), np.linspace(v0, v1, 11)
    np.testing.assert_allclose(s2.grid(us, vs), T.apply_points(s.grid(us, vs), M), rtol=0, atol=1e-13)
    for a, b in zip(s2.grid_derivatives(us, vs), s.grid_derivatives(us, vs)):
        np.testing.assert_allclose(a, T.apply_vectors(b, M), rtol=1e-12, atol=1e-11 * np.max(np.abs(a)))


def test_bezier_surface_transform_exact():
    rng = np.random.default_rng(111)
    s = BezierSurface(wavy_net(4, 3))
    s2 = s.transform(M)
    assert type(s2) is BezierSurface
    u, v = rng.uniform(0, 1, 30), rng.uniform(0, 1, 30)
    np.testing.assert_allclose(s2.evaluate(u, v), T.apply_points(s.evaluate(u, v), M), rtol=0, atol=1e-13)


def test_inputs_not_mutated_and_read_only():
    rng = np.random.default_rng(112)
    net = wavy_net(5, 4)
    w = rng.uniform(0.5, 2, (5, 4))
    ku = list(open_uniform_knots(5, 2))
    n0, w0 = net.copy(), w.copy()
    s = BSplineSurface(net, 2, 3, knots_u=ku, weights=w)
    s.grid(np.linspace(0, 3, 4), np.linspace(0, 1, 3))
    s.transform(M)
    np.testing.assert_array_equal(net, n0)
    np.testing.assert_array_equal(w, w0)
    for arr in (s.net, s.weights, s.knots_u, s.knots_v):
        with pytest.raises(ValueError):
            arr.flat[0] = 7.0
    net[0, 0] = 99.0
    assert not np.any(s.net == 99.0)


def test_2d_net_gets_z_zero():
    s = BSplineSurface(np.zeros((4, 4, 2)) + np.arange(4)[:, None, None], 3, 3)
    assert s.net.shape == (4, 4, 3)
    np.testing.assert_array_equal(s.evaluate(0.5, 0.5)[2], 0.0)


# ---------------------------------------------------------------------------
# bad input: each case a ValueError naming the parameter
# ---------------------------------------------------------------------------
NET = wavy_net(5, 4)
NAN_NET = NET.copy()
NAN_NET[2, 1, 0] = np.nan
INF_NET = NET.copy()
INF_NET[0, 3, 2] = np.inf
OK_KU = [0, 0, 0, 0, 1, 2, 2, 2, 2]    # n = 5, degree 3
OK_KV = [0, 0, 0, 1, 2, 2, 2]          # m = 4, degree 2


@pytest.mark.parametrize("kwargs, name", [
    (dict(net=[]), "net"),
    (dict(net=np.zeros((0, 4, 3))), "net"),
    (dict(net=[[[0, 0, 0], [1, 0, 0]], [[0, 1, 0]]]), "net"),                 # ragged
    (dict(net=NET[0]), "net"),                                                # 2-D array, not a net
    (dict(net=np.zeros((4, 4, 4))), "net"),                                   # 4 coordinates
    (dict(net=NAN_NET), "net"),
    (dict(net=INF_NET), "net"),
    (dict(net=NET[:3], degree_u=3, degree_v=2), "net"),                       # too few points in u
    (dict(net=NET[:, :2], degree_u=3, degree_v=2), "net"),                    # too few points in w
    (dict(net=NET, degree_u=0, degree_v=2), "degree_u"),
    (dict(net=NET, degree_u=3, degree_v=0), "degree_v"),
    (dict(net=NET, degree_u=-2, degree_v=2), "degree_u"),
    (dict(net=NET, degree_u=3.0, degree_v=2), "degree_u"),
    (dict(net=NET, degree_u=3, degree_v="2"), "degree_v"),
    (dict(net=NET, degree_u=3, degree_v=2, knots_u=[0, 0, 0, 0, 2, 1, 2, 2, 2]), "knots_u"),   # decreasing
    (dict(net=NET, degree_u=3, degree_v=2, knots_v=[0, 0, 0, 1.5, 1, 2, 2]), "knots_v"),
    (dict(net=NET, degree_u=3, degree_v=2, knots_u=[0, 0, 0, 0, 1, 2, 2, 2]), "knots_u"),      # count
    (dict(net=NET, degree_u=3, degree_v=2, knots_v=[0, 0, 0, 1, 2, 2, 2, 2]), "knots_v"),
    (dict(net=NET, degree_u=3, degree_v=2, knots_u=[0, 0, 0, 0, np.nan, 2, 2, 2, 2]), "knots_u"),
    (dict(net=NET, degree_u=3, degree_v=2, knots_v=[0, 0, 0, np.inf, 2, 2, 2]), "knots_v"),
    (dict(net=NET, degree_u=3, degree_v=2, knots_u=np.array(OK_KU)[None]), "knots_u"),         # 2-D
    (dict(net=NET, degree_u=3, degree_v=2, weights=np.ones((5, 3))), "weights"),                # shape
    (dict(net=NET, degree_u=3, degree_v=2, weights=np.ones(20)), "weights"),
    (dict(net=NET, degree_u=3, degree_v=2, weights=np.where(np.eye(5, 4) > 0, 0.0, 1.0)), "weights"),
    (dict(net=NET, degree_u=3, degree_v=2, weights=-np.ones((5, 4))), "weights"),
    (dict(net=NET, degree_u=3, degree_v=2, weights=np.full((5, 4), np.nan)), "weights"),
    (dict(net=NET, degree_u=3, degree_v=2, weights=np.full((5, 4), np.inf)), "weights"),
])
def test_bspline_surface_bad_input(kwargs, name):
    with pytest.raises(ValueError, match=name):
        BSplineSurface(**kwargs)


def test_good_knots_of_the_bad_cases_are_accepted():
    # the bad-input table differs from these only in the offending entry
    s = BSplineSurface(NET, 3, 2, knots_u=OK_KU, knots_v=OK_KV, weights=np.ones((5, 4)))
    assert s.domain == ((0.0, 2.0), (0.0, 2.0))


@pytest.mark.parametrize("net", [[], np.zeros((1, 3, 3)), np.zeros((3, 1, 3)), NAN_NET, INF_NET,
                                 [[[0, 0, 0], [1, 0, 0]], [[0, 1, 0]]]])
def test_bezier_surface_bad_input(net):
    with pytest.raises(ValueError, match="net"):
        BezierSurface(net)


def test_parameters_outside_domain_name_u_and_w():
    s = BSplineSurface(NET, 3, 2)
    with pytest.raises(ValueError, match="u"):
        s.evaluate(2.5, 0.5)
    with pytest.raises(ValueError, match="w"):
        s.evaluate(0.5, -0.5)
    with pytest.raises(ValueError, match="w"):
        s.grid([0.5], [np.nan])
    with pytest.raises(ValueError, match="u"):
        s.grid_derivatives([[0.5]], [0.5])


@st.composite
def surfaces(draw):
    """Random (rational) B-spline surfaces with random clamped non-uniform knots."""
    def direction():
        p = draw(st.integers(1, 4))
        n = draw(st.integers(p + 1, p + 5))
        inner = sorted(draw(st.lists(st.floats(0.05, 0.95), min_size=n - p - 1, max_size=n - p - 1, unique=True)))
        return p, n, [0.0] * (p + 1) + inner + [1.0] * (p + 1)

    (pu, n, ku), (pv, m, kv) = direction(), direction()
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    w = rng.uniform(0.3, 3.0, (n, m)) if draw(st.booleans()) else None
    return BSplineSurface(rng.normal(size=(n, m, 3)), pu, pv, ku, kv, weights=w), rng


@given(surfaces())
@settings(max_examples=40, deadline=None)
def test_property_translation_invariance_and_grid(data):
    # bases sum to one (also with weights), so moving every net point by c moves the surface by c
    s, rng = data
    c = np.array([3.0, -2.0, 0.5])
    moved = BSplineSurface(s.net + c, s.degree_u, s.degree_v, s.knots_u, s.knots_v, s.weights)
    u, v = rng.uniform(0, 1, 50), rng.uniform(0, 1, 50)
    np.testing.assert_allclose(moved.evaluate(u, v), s.evaluate(u, v) + c, rtol=0, atol=1e-12)
    for a, b in zip(moved.derivatives(u, v), s.derivatives(u, v)):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-9 * (1 + np.max(np.abs(b))))
    us, vs = np.sort(rng.uniform(0, 1, 9)), np.sort(rng.uniform(0, 1, 7))
    uu, vv = np.meshgrid(us, vs, indexing="ij")
    np.testing.assert_allclose(s.grid(us, vs), s.evaluate(uu, vv), rtol=0, atol=1e-12 * (1 + np.max(np.abs(s.net))))
