"""B-rep builds of the chapter's surfaces: validity, exact kernel geometry, points on the faces,
volumes against closed forms (Pappus, frustum, sphere, torus) computed here, independently."""
import math

import numpy as np
import pytest
from OCP.BRepCheck import BRepCheck_Analyzer
from scipy.interpolate import BSpline

import parasurf as ps
from parasurf.analytic import transforms
from parasurf.brep import BrepBuild, build, to_brep

PI = math.pi


def valid(b):
    return BRepCheck_Analyzer(b.shape.wrapped).IsValid()


def grid(lo, hi, n):
    return np.linspace(lo, hi, n)


def tp(t, phi):
    return np.meshgrid(t, phi, indexing="ij")


# -- elementary quadrics -----------------------------------------------------------------------

def test_sphere_is_an_exact_spherical_solid_placed_about_x(brep_tools):
    r, c = 2.0, np.array([1.0, -2.0, 0.5])
    b = build(ps.Sphere(r, center=c))
    assert isinstance(b, BrepBuild) and b.exact and b.tolerance == 0.0 and b.kind == "sphere"
    assert type(b.shape).__name__ == "Solid" and valid(b)
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_SphericalSurface"
    assert g.Radius() == pytest.approx(r, rel=1e-15)
    np.testing.assert_allclose(brep_tools.xyz(g.Location()), c, atol=1e-14)
    assert abs(abs(g.Axis().Direction().X()) - 1.0) < 1e-14  # axis along x as in Eq. 6-2
    assert brep_tools.volume(b.shape) == pytest.approx(4 / 3 * PI * r ** 3, rel=1e-10)
    # Eq. 6-2 by hand: Q = c + [r cos th, r sin th cos phi, r sin th sin phi]
    th, ph = tp(grid(0, PI, 7), grid(0, 2 * PI, 9))
    q = c + np.stack([r * np.cos(th), r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph)], -1)
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 2 * r


def test_torus_circular_section_is_toroidal_with_pappus_volume(brep_tools):
    h, k, a = 0.5, 3.0, 1.0
    b = build(ps.Torus(h, k, a, a))
    assert b.exact and b.kind == "torus" and type(b.shape).__name__ == "Solid" and valid(b)
    # the closed section is revolved as two half arcs (two faces; see revolve.build)
    assert brep_tools.geom_types(b.shape) == ["Geom_ToroidalSurface"] * 2
    assert brep_tools.volume(b.shape) == pytest.approx(2 * PI ** 2 * k * a ** 2, rel=1e-10)
    th, ph = tp(grid(0, 2 * PI, 9), grid(0, 2 * PI, 9))
    rad = k + a * np.sin(th)  # Eq. 6-4
    q = np.stack([h + a * np.cos(th), rad * np.cos(ph), rad * np.sin(ph)], -1)
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 8


def test_elliptic_torus_revolves_an_exact_ellipse(brep_tools):
    h, k, a, bb = 0.0, 4.0, 1.5, 0.5
    b = build(ps.Torus(h, k, a, bb))
    for g in brep_tools.geom_surfaces(b.shape):
        assert type(g).__name__ == "Geom_SurfaceOfRevolution"
        basis = g.BasisCurve()
        while type(basis).__name__ == "Geom_TrimmedCurve":
            basis = basis.BasisCurve()
        assert type(basis).__name__ == "Geom_Ellipse"
        assert (basis.MajorRadius(), basis.MinorRadius()) == (a, bb)
    # Pappus: area of the ellipse section times the path of its centroid
    assert brep_tools.volume(b.shape) == pytest.approx(2 * PI * k * PI * a * bb, rel=1e-9)


def test_cylinder_and_cone_faces_are_elementary(brep_tools):
    b = build(ps.Cylinder(1.5, 4.0))
    assert type(b.shape).__name__ == "Face" and b.exact and valid(b)
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_CylindricalSurface" and g.Radius() == pytest.approx(1.5, rel=1e-15)
    assert brep_tools.area(b.shape) == pytest.approx(2 * PI * 1.5 * 4.0, rel=1e-10)
    c = build(ps.Cone(1.0, 2.0, 3.0))
    assert brep_tools.geom_types(c.shape) == ["Geom_ConicalSurface"]
    assert brep_tools.area(c.shape) == pytest.approx(PI * (1 + 2) * math.hypot(3.0, 1.0), rel=1e-10)
    t, ph = tp(grid(0, 1, 5), grid(0, 2 * PI, 7))
    rad = 1.0 + t
    q = np.stack([3 * t, rad * np.cos(ph), rad * np.sin(ph)], -1)
    assert brep_tools.max_distance(c.shape, q) < 1e-12 * 5


def test_example_6_1_cone_contains_the_text_point(brep_tools):
    # Ex. 6-1: P1 [1 1 0], P2 [6 2 0]; Q(1/2, pi/3) = [7/2, 3/4, 3 sqrt3 / 4] (printed 1.3: rounded)
    b = build(ps.Revolution(ps.Line([1, 1, 0], [6, 2, 0])))
    assert brep_tools.geom_types(b.shape) == ["Geom_ConicalSurface"]
    assert brep_tools.max_distance(b.shape, [3.5, 0.75, 3 * math.sqrt(3) / 4]) < 1e-12


def test_disc_from_a_radial_line_is_planar(brep_tools):
    # a line perpendicular to the axis, not touching it: a disc with a hole (Fig. 6-3)
    b = build(ps.Revolution(ps.Line([1.0, 0.5, 0], [1.0, 2.0, 0])))
    assert brep_tools.geom_types(b.shape) == ["Geom_Plane"]
    assert brep_tools.area(b.shape) == pytest.approx(PI * (4 - 0.25), rel=1e-10)


@pytest.mark.parametrize("r1, r2, length", [(1.0, 2.0, 3.0), (2.0, 2.0, 1.5), (0.0, 1.0, 2.0)])
def test_closed_polygon_profile_from_axis_to_axis_gives_a_frustum_solid(brep_tools, r1, r2, length):
    pts = [[0, 0], [0, r1], [length, r2], [length, 0]] if r1 > 0 else [[0, 0], [length, r2], [length, 0]]
    b = build(ps.Revolution(ps.Polyline(pts)))
    assert type(b.shape).__name__ == "Solid" and valid(b)
    expected = PI * length * (r1 * r1 + r1 * r2 + r2 * r2) / 3  # frustum of a cone
    assert brep_tools.volume(b.shape) == pytest.approx(expected, rel=1e-10)


def test_fig_6_4_closed_polygon_pappus(brep_tools):
    # cone with a cylindrical hole: a closed polygon off the axis; Pappus V = 2 pi A ybar,
    # A and ybar by the shoelace formula here
    p = np.array([[0.0, 1.0], [4.0, 1.0], [4.0, 2.0], [0.0, 3.0]])
    b = build(ps.Revolution(ps.Polyline(p, closed=True)))
    x, y = p[:, 0], p[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    a = 0.5 * cross.sum()
    ybar = ((y + yn) * cross).sum() / (6 * a)
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert sorted(brep_tools.geom_types(b.shape)) == sorted(
        ["Geom_CylindricalSurface", "Geom_Plane", "Geom_ConicalSurface", "Geom_Plane"])
    assert brep_tools.volume(b.shape) == pytest.approx(2 * PI * abs(a) * ybar, rel=1e-10)


def _untrim(c):
    while type(c).__name__ == "Geom_TrimmedCurve":
        c = c.BasisCurve()
    return c


def _conic_basis(shape, brep_tools):
    (g,) = brep_tools.geom_surfaces(shape)
    assert type(g).__name__ == "Geom_SurfaceOfRevolution"
    c = g.BasisCurve()
    while type(c).__name__ == "Geom_TrimmedCurve":
        c = c.BasisCurve()
    return type(c).__name__


def test_ellipsoid_of_revolution_exact_ellipse_and_volume(brep_tools):
    a, bb = 3.0, 1.25
    b = build(ps.Ellipsoid(a, bb))
    assert _conic_basis(b.shape, brep_tools) == "Geom_Ellipse"
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(4 / 3 * PI * a * bb * bb, rel=1e-10)
    th, ph = tp(grid(0, PI, 7), grid(0, 2 * PI, 7))
    q = np.stack([a * np.cos(th), bb * np.sin(th) * np.cos(ph), bb * np.sin(th) * np.sin(ph)], -1)  # Eq. 6-3
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 6


def test_prolate_ellipsoid_minor_axis_along_x(brep_tools):
    # a < b puts the ellipse's major axis on y: the parameter shift must keep the points right
    a, bb = 1.0, 2.5
    b = build(ps.Ellipsoid(a, bb))
    th, ph = tp(grid(0, PI, 7), grid(0, 2 * PI, 7))
    q = np.stack([a * np.cos(th), bb * np.sin(th) * np.cos(ph), bb * np.sin(th) * np.sin(ph)], -1)
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 5
    assert brep_tools.volume(b.shape) == pytest.approx(4 / 3 * PI * a * bb * bb, rel=1e-10)
    # the face parametrisation is the analytic one (U = phi, V = t - pi/2 on the Geom_Ellipse)
    (g,) = brep_tools.geom_surfaces(b.shape)
    uv = b.face_param(th, ph)
    pts = np.array([[brep_tools.xyz(g.Value(*map(float, w)))] for w in uv.reshape(-1, 2)]).reshape(q.shape)
    np.testing.assert_allclose(pts, q, atol=1e-12)


def test_triaxial_ellipsoid_is_exact_nurbs_solid(brep_tools):
    a, bb, c = 1.0, 2.0, 3.0
    b = build(ps.Ellipsoid(a, bb, c))
    assert b.exact and b.kind == "ellipsoid-triaxial" and type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(4 / 3 * PI * a * bb * c, rel=1e-9)
    th, ph = tp(grid(0, PI, 7), grid(0, 2 * PI, 9))
    q = np.stack([a * np.cos(th), bb * np.sin(th) * np.cos(ph), c * np.sin(th) * np.sin(ph)], -1)
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 6


def test_paraboloid_exact_parabola(brep_tools):
    a, tmax = 0.5, 2.0
    b = build(ps.Paraboloid(a, tmax))
    assert _conic_basis(b.shape, brep_tools) == "Geom_Parabola"
    assert type(b.shape).__name__ == "Face"
    th, ph = tp(grid(0, tmax, 7), grid(0, 2 * PI, 7))
    q = np.stack([a * th ** 2, 2 * a * th * np.cos(ph), 2 * a * th * np.sin(ph)], -1)  # Eq. 6-5
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 4
    (g,) = brep_tools.geom_surfaces(b.shape)
    uv = b.face_param(th, ph)
    pts = np.array([brep_tools.xyz(g.Value(*map(float, w))) for w in uv.reshape(-1, 2)]).reshape(q.shape)
    np.testing.assert_allclose(pts, q, atol=1e-12)


def test_hyperboloid_of_two_sheets_exact_hyperbola(brep_tools):
    a, bb, tmax = 1.0, 0.5, 1.2
    b = build(ps.Hyperboloid(a, bb, tmax))
    assert _conic_basis(b.shape, brep_tools) == "Geom_Hyperbola"
    th, ph = tp(grid(0, tmax, 7), grid(0, 2 * PI, 7))
    q = np.stack([a / np.cos(th), bb * np.tan(th) * np.cos(ph), bb * np.tan(th) * np.sin(ph)], -1)  # Eq. 6-6
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 5
    (g,) = brep_tools.geom_surfaces(b.shape)
    uv = b.face_param(th, ph)
    pts = np.array([brep_tools.xyz(g.Value(*map(float, w))) for w in uv.reshape(-1, 2)]).reshape(q.shape)
    np.testing.assert_allclose(pts, q, atol=1e-12)


def test_hyperboloid_of_one_sheet_from_a_skew_line(brep_tools):
    p1, p2 = np.array([-2.0, 1.0, -1.0]), np.array([2.0, 1.0, 1.0])
    b = build(ps.HyperboloidOneSheet(p1, p2))
    assert _conic_basis(b.shape, brep_tools) == "Geom_Line"
    t, ph = tp(grid(0, 1, 7), grid(0, 2 * PI, 9))
    p = p1 + (p2 - p1) * t[..., None]
    q = np.stack([p[..., 0], p[..., 1] * np.cos(ph) - p[..., 2] * np.sin(ph),
                  p[..., 1] * np.sin(ph) + p[..., 2] * np.cos(ph)], -1)
    assert brep_tools.max_distance(b.shape, q) < 1e-9 * 5
    # throat radius: distance from the x axis to the line, here |y| = 1 at x = 0
    # (all points satisfy y^2 + z^2 - x^2 / 4 = 1: the implicit hyperboloid)
    np.testing.assert_allclose(q[..., 1] ** 2 + q[..., 2] ** 2 - q[..., 0] ** 2 / 4, 1.0, atol=1e-12)


def test_elliptic_cone_exact_ruled_nurbs(brep_tools):
    a, bb, c = 1.0, 2.0, 3.0
    b = build(ps.EllipticCone(a, bb, c, u_range=(0.0, 1.0)))
    assert b.exact and b.kind == "elliptic-cone" and valid(b)
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_BSplineSurface" and g.UDegree() == 1
    assert g.IsURational() or g.IsVRational()
    u, w = tp(grid(0, 1, 6), grid(0, 2 * PI, 13))
    q = np.stack([a * u * np.cos(w), bb * u * np.sin(w), c * u], -1)  # Eq. 6-32
    assert brep_tools.max_distance(b.shape, q) < 1e-12 * 6
    # every u = const section is the ellipse (x/(a u))^2 + (y/(b u))^2 = 1 at z = c u
    for uu in (0.25, 0.5, 1.0):
        v = np.linspace(0, 1, 11)
        p = np.array([brep_tools.xyz(g.Value(uu, float(x) * (g.Bounds()[3] - g.Bounds()[2]) + g.Bounds()[2]))
                      for x in v])
        np.testing.assert_allclose((p[:, 0] / (a * uu)) ** 2 + (p[:, 1] / (bb * uu)) ** 2, 1.0, atol=1e-13)
        np.testing.assert_allclose(p[:, 2], c * uu, atol=1e-14)


# -- revolutions of splines and blends ---------------------------------------------------------

def test_example_6_2_parabolic_blend_revolution(brep_tools):
    b = build(ps.Revolution(ps.ParabolicBlend([0, 1, 0], [2, 3, 0], [4, 1, 0], [5, 2, 0])))
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_SurfaceOfRevolution"
    assert type(_untrim(g.BasisCurve())).__name__ == "Geom_BezierCurve"
    # By hand, (1/2)[A][G] rows (x, y): (-1, 7), (1, -11), (4, 0), (4, 6); at t = 1/2 with
    # [1/8 1/4 1/2 1]: x = 6.125 / 2 = 3.0625, y = 4.125 / 2 = 2.0625.
    # Erratum: the text's third matrix shows the last row as [1 6 0 1]; it is [4 6 0 1].
    y = 2.0625
    q = [3.0625, y * math.cos(PI / 3), y * math.sin(PI / 3)]
    assert brep_tools.max_distance(b.shape, q) < 1e-12
    uv = b.face_param(0.5, PI / 3)
    np.testing.assert_allclose(brep_tools.xyz(g.Value(*map(float, uv))), q, atol=1e-13)


def test_bspline_profile_revolution_keeps_poles_and_knots(brep_tools):
    pts = np.array([[0, 1, 0], [1, 2, 0], [2, 1.5, 0], [3, 2.5, 0], [4, 1, 0]], dtype=float)
    prof = ps.BSplineCurve(pts, degree=2)
    b = build(ps.Revolution(prof, angle=PI))
    (g,) = brep_tools.geom_surfaces(b.shape)
    c = _untrim(g.BasisCurve())
    assert type(c).__name__ == "Geom_BSplineCurve" and c.Degree() == 2 and c.NbPoles() == 5
    np.testing.assert_allclose([brep_tools.xyz(c.Pole(i)) for i in range(1, 6)], pts, atol=0)
    knots = np.array(prof.knots)
    flat = [c.Knot(i) for i in range(1, c.NbKnots() + 1) for _ in range(c.Multiplicity(i))]
    np.testing.assert_array_equal(flat, knots)
    assert type(b.shape).__name__ == "Face"  # half turn: open


def _mug_profile():
    v = [[0, 0.684], [0.302, 0.684], [0.302, 0.684], [1.598, -0.288], [1.088, 0.405], [0.374, 0.773],
         [0.848, 0.993], [1.232, 1.446], [1.451, 1.875], [1.502, 2.631], [1.448, 3.308], [1.226, 4.076],
         [1.397, 4.449], [1.398, 4.592], [1.268, 4.572], [1.241, 4.485], [1.109, 4.170], [1.214, 3.669],
         [1.313, 2.889], [1.310, 2.280], [1.172, 1.575], [0.629, 1.119], [0.281, 0.882], [0.278, 0.891],
         [0, 0.897]]
    return np.array(v, dtype=float)


def test_mug_is_a_valid_solid_with_pappus_volume(brep_tools):
    """Fig. 6-10: the 25-vertex open B-spline (k = 4: degree 3) from the axis to the axis, about y."""
    v = _mug_profile()
    prof = ps.BSplineCurve(v, degree=3)
    b = build(ps.Revolution(prof, axis_direction=(0, 1, 0)))
    assert type(b.shape).__name__ == "Solid" and valid(b) and b.exact
    # Independent reference: scipy's B-spline on the text's open uniform knot vector,
    # V = pi |closed integral of x^2 dy| (the closing segment on the axis has x = 0)
    n, k = len(v), 3
    knots = np.r_[[0] * (k + 1), np.arange(1, n - k), [n - k] * (k + 1)].astype(float)
    spl = BSpline(knots, v, k)
    dspl = spl.derivative()
    xg, wg = np.polynomial.legendre.leggauss(12)
    total = 0.0
    for a, bnd in zip(knots[k:n], knots[k + 1:n + 1]):
        if bnd <= a:
            continue
        t = 0.5 * (bnd - a) * xg + 0.5 * (a + bnd)
        p, d = spl(t), dspl(t)
        total += 0.5 * (bnd - a) * np.sum(wg * p[:, 0] ** 2 * d[:, 1])
    expected = PI * abs(total)
    assert expected > 0
    from brep_helpers import revolution_face_volume
    assert revolution_face_volume(b.shape) == pytest.approx(expected, rel=1e-11)
    # the kernel's own integrator agrees only to ~1e-7 here (it stalls with an error estimate of 2.6e-6)
    assert brep_tools.volume(b.shape) == pytest.approx(expected, rel=1e-6)


# -- patches -----------------------------------------------------------------------------------

def _de_casteljau(net, u, w):
    p = np.asarray(net, dtype=float)
    while p.shape[0] > 1:
        p = (1 - u) * p[:-1] + u * p[1:]
    p = p[0]
    while p.shape[0] > 1:
        p = (1 - w) * p[:-1] + w * p[1:]
    return p[0]


def test_bezier_surface_from_its_own_poles(brep_tools):
    rng = np.random.default_rng(1)
    net = rng.random((4, 3, 3)) * [4, 4, 1] + np.array([[[i, j, 0] for j in range(3)] for i in range(4)])
    b = build(ps.BezierSurface(net))
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_BezierSurface" and g.UDegree() == 3 and g.VDegree() == 2 and b.exact
    poles = np.array([[brep_tools.xyz(g.Pole(i + 1, j + 1)) for j in range(3)] for i in range(4)])
    np.testing.assert_array_equal(poles, net)
    for u, w in [(0.3, 0.7), (0.0, 0.5), (1.0, 1.0), (0.61, 0.12)]:
        uv = b.face_param(u, w)
        np.testing.assert_allclose(brep_tools.xyz(g.Value(*map(float, uv))), _de_casteljau(net, u, w), atol=1e-13)


def test_bspline_and_nurbs_surfaces_keep_knots_multiplicities_weights(brep_tools):
    rng = np.random.default_rng(2)
    net = rng.random((6, 5, 3)) + np.array([[[i, j, 0] for j in range(5)] for i in range(6)])
    ku = np.array([0, 0, 0, 0, 1.5, 1.5, 3, 3, 3, 3], dtype=float)  # interior knot of multiplicity 2
    kv = np.array([0, 0, 0, 1, 2, 3, 3, 3], dtype=float)
    wts = rng.random((6, 5)) + 0.5
    for weights in (None, wts):
        s = ps.BSplineSurface(net, 3, 2, knots_u=ku, knots_v=kv, weights=weights)
        b = build(s)
        (g,) = brep_tools.geom_surfaces(b.shape)
        assert type(g).__name__ == "Geom_BSplineSurface" and b.exact
        assert (g.UDegree(), g.VDegree()) == (3, 2)
        assert [g.UKnot(i) for i in range(1, g.NbUKnots() + 1)] == [0, 1.5, 3]
        assert [g.UMultiplicity(i) for i in range(1, g.NbUKnots() + 1)] == [4, 2, 4]
        assert [g.VMultiplicity(i) for i in range(1, g.NbVKnots() + 1)] == [3, 1, 1, 3]
        assert bool(g.IsURational() or g.IsVRational()) == (weights is not None)
        if weights is not None:
            got = np.array([[g.Weight(i + 1, j + 1) for j in range(5)] for i in range(6)])
            np.testing.assert_allclose(got, wts, rtol=1e-15)
        # reference: scipy tensor product in homogeneous coordinates
        w = np.ones((6, 5)) if weights is None else wts
        hom = np.concatenate([net * w[..., None], w[..., None]], axis=-1)
        for u, v in [(0.2, 0.4), (1.5, 2.9), (2.99, 0.01), (3.0, 3.0)]:
            bu = BSpline(ku, np.eye(6), 3)(u)
            bv = BSpline(kv, np.eye(5), 2)(v)
            h = np.einsum("i,j,ijk->k", bu, bv, hom)
            uv = b.face_param(u, v)
            np.testing.assert_allclose(brep_tools.xyz(g.Value(*map(float, uv))), h[:3] / h[3], atol=1e-12)


def test_bilinear_is_a_degree_one_bezier(brep_tools):
    p00, p01, p10, p11 = [0, 0, 1], [1, 1, 1], [1, 0, 0], [0, 1, 0]
    b = build(ps.Bilinear(p00, p01, p10, p11))
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_BezierSurface" and (g.UDegree(), g.VDegree()) == (1, 1)
    # centre: the mean of the corners (Fig. 6-26)
    assert brep_tools.max_distance(b.shape, np.mean([p00, p01, p10, p11], axis=0)) < 1e-14
    u, w = 0.25, 0.8
    q = (np.array(p00) * (1 - u) * (1 - w) + np.array(p01) * (1 - u) * w + np.array(p10) * u * (1 - w)
         + np.array(p11) * u * w)
    np.testing.assert_allclose(brep_tools.xyz(g.Value(*b.face_param(u, w))), q, atol=1e-15)


def test_bicubic_coons_net(brep_tools):
    corners = np.array([[[0, 0, 0], [0, 3, 0]], [[3, 0, 0], [3, 3, 1]]], dtype=float)
    tu = np.array([[[3, 0, 1], [3, 0, 0]], [[3, 0, -1], [3, 0, 2]]], dtype=float)
    tw = np.array([[[0, 3, 0], [0, 3, 1]], [[0, 3, 0], [0, 3, 0]]], dtype=float)
    tw2 = np.zeros((2, 2, 3))
    s = ps.BicubicCoons(corners, tu, tw, tw2)
    b = build(s)
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert type(g).__name__ == "Geom_BezierSurface" and (g.UDegree(), g.VDegree()) == (3, 3) and b.exact
    # the patch reproduces its corners and corner tangents (Hermite data): P(i, j), dP/du = 3 (b1 - b0)
    for i in (0, 1):
        for j in (0, 1):
            np.testing.assert_allclose(brep_tools.xyz(g.Value(float(i), float(j))), corners[i, j], atol=1e-14)
    d1 = 3 * (brep_tools.xyz(g.Pole(2, 1)) - brep_tools.xyz(g.Pole(1, 1)))
    np.testing.assert_allclose(d1, tu[0, 0], atol=1e-13)


def test_linear_coons_of_polynomial_boundaries_is_exact(brep_tools):
    cu0 = ps.BezierCurve([[0, 0, 0], [1, 0, 1], [2, 0, 0]])
    cu1 = ps.Line([0, 2, 0], [2, 2, 0])
    c0w = ps.Line([0, 0, 0], [0, 2, 0])
    c1w = ps.BezierCurve([[2, 0, 0], [2, 1, 2], [2, 1.5, 1], [2, 2, 0]])
    b = build(ps.LinearCoons(cu0, cu1, c0w, c1w))
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert b.exact and b.kind == "coons-linear" and type(g).__name__ == "Geom_BSplineSurface"
    rng = np.random.default_rng(3)
    for u, w in rng.random((12, 2)):
        # the linear Coons formula written out here from the boundary curves
        q = ((1 - w) * cu0.evaluate(u) + w * cu1.evaluate(u) + (1 - u) * c0w.evaluate(w) + u * c1w.evaluate(w)
             - ((1 - u) * (1 - w) * cu0.evaluate(0.0) + (1 - u) * w * cu1.evaluate(0.0)
                + u * (1 - w) * cu0.evaluate(1.0) + u * w * cu1.evaluate(1.0)))
        np.testing.assert_allclose(brep_tools.xyz(g.Value(*map(float, b.face_param(u, w)))), q, atol=1e-13)


# -- ruled -------------------------------------------------------------------------------------

def test_ruled_between_polynomial_curves_is_exact(brep_tools):
    c0 = ps.HermiteCubic([0, 0, 0], [3, 0, 0], [0, 6, 0], [0, 6, 0])  # a curve with a hump
    c1 = ps.Line([0, 1, 6], [3, 1, 6])
    b = build(ps.Ruled(c0, c1))
    (g,) = brep_tools.geom_surfaces(b.shape)
    assert b.exact and type(g).__name__ == "Geom_BSplineSurface" and g.UDegree() == 1
    for u, w in [(0.5, 0.5), (0.1, 0.9), (1.0, 0.3)]:
        q = (1 - u) * c0.evaluate(w) + u * c1.evaluate(w)  # Eq. 6-43
        np.testing.assert_allclose(brep_tools.xyz(g.Value(*map(float, b.face_param(u, w)))), q, atol=1e-13)


def test_ruled_loft_between_coaxial_circles_is_an_exact_frustum_solid(brep_tools):
    r1, r2, h = 1.0, 2.0, 3.0
    b = build(ps.Ruled(ps.Ellipse(r1, r1), ps.Ellipse(r2, r2, center=(0, 0, h))))
    assert b.exact and type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(PI * h * (r1 ** 2 + r1 * r2 + r2 ** 2) / 3, rel=1e-10)


def test_ruled_loft_between_crossed_ellipses_volume(brep_tools):
    # section at height u h is the ellipse with semi-axes (1 + u, 2 - u): V = h int pi (1+u)(2-u) du = 13 pi h / 6
    h = 3.0
    b = build(ps.Ruled(ps.Ellipse(1, 2), ps.Ellipse(2, 1, center=(0, 0, h))))
    assert b.exact and type(b.shape).__name__ == "Solid"
    assert brep_tools.volume(b.shape) == pytest.approx(13 * PI * h / 6, rel=1e-10)


def test_ruled_with_a_hyperbola_is_fitted_within_its_tolerance(brep_tools):
    c0, c1 = ps.Hyperbola(1, 1, 1.0), ps.Line([0, 0, 3], [2, 0, 3])
    s = ps.Ruled(c0, c1)
    b = build(s)
    assert not b.exact and b.tolerance > 0 and b.kind == "ruled-fitted"
    u, w = tp(grid(0, 1, 5), grid(0, 1, 17))
    assert brep_tools.max_distance(b.shape, s.evaluate(u, w)) <= b.tolerance


# -- sweeps ------------------------------------------------------------------------------------

def test_example_6_5_translation_sweep_is_an_exact_extrusion(brep_tools):
    prof = ps.HermiteCubic([0, 3, 0], [3, 0, 0], [3, 0, 0], [3, 0, 0])
    b = build(ps.Sweep.translation(prof, [0, 0, 10]))
    assert b.exact and b.kind == "sweep-translation"
    assert brep_tools.geom_types(b.shape) == ["Geom_SurfaceOfLinearExtrusion"]
    # Ex. 6-5 prints Q(0.5, 0.5) = [3 1.5 5]. By hand, the normalized cubic (Eq. 5-27) at t = 1/2 is
    # (P1 + P2)/2 + (P1' - P2')/8 = [1.5 1.5 0], so Q(0.5, 0.5) = [1.5 1.5 5].
    # Erratum: the printed Hermite matrix has second row [-3 3 -2 1] (should be [-3 3 -2 -1]),
    # which gives the coefficient row (6 -9) instead of (0 -9) and x = 3 instead of 1.5.
    assert brep_tools.max_distance(b.shape, [1.5, 1.5, 5.0]) < 1e-12
    assert brep_tools.max_distance(b.shape, [3.0, 1.5, 5.0]) > 0.5


def test_closed_polygon_translation_sweep_is_a_prism_solid(brep_tools):
    sq = ps.Polyline([[0, 0, 0], [2, 0, 0], [2, 1, 0], [0, 1, 0]], closed=True)
    b = build(ps.Sweep.translation(sq, [0.5, 0, 3]))
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(2 * 1 * 3, rel=1e-12)  # base area x height


def test_example_6_4_helical_sweep_fitted_within_tolerance(brep_tools):
    s = ps.Sweep.helical(ps.Line([0, 0, 0], [0, 3, 0]), [0, 0, 0], [1, 0, 0], 10.0, 1.0)
    b = build(s)
    assert not b.exact and b.kind == "sweep-helical" and b.tolerance > 0 and valid(b)
    # Ex. 6-4: Q(0.5, 0.5) = [l s, 3t cos 2 pi s, 3t sin 2 pi s] = [5, -1.5, 0]
    assert brep_tools.max_distance(b.shape, [5.0, -1.5, 0.0]) <= b.tolerance
    t, ss = tp(grid(0, 1, 5), grid(0, 1, 41))
    q = np.stack([10 * ss, 3 * t * np.cos(2 * PI * ss), 3 * t * np.sin(2 * PI * ss)], -1)
    assert brep_tools.max_distance(b.shape, q) <= b.tolerance


class _Ex66Path(ps.Curve):
    """Ex. 6-6 path x = 10 s, y = cos(pi s) - 1, s in [0, 1]."""

    @property
    def domain(self):
        return (0.0, 1.0)

    def _evaluate(self, s):
        return np.stack([10 * s, np.cos(PI * s) - 1, np.zeros_like(s)], -1)

    def _derivative(self, s, n):
        if n == 1:
            return np.stack([np.full_like(s, 10.0), -PI * np.sin(PI * s), np.zeros_like(s)], -1)
        return np.stack([np.zeros_like(s), -PI ** 2 * np.cos(PI * s), np.zeros_like(s)], -1)


@pytest.mark.parametrize("frame", ["tangent", "rmf"])  # the path is straight at s = 1/2: no Frenet frame
def test_example_6_6_square_along_a_path_is_a_capped_solid(brep_tools, frame):
    sq = ps.Polyline([[0, -1, 1], [0, -1, -1], [0, 1, -1], [0, 1, 1]], closed=True)
    s = ps.PathSweep(sq, _Ex66Path(), frame)
    b = build(s)
    assert type(b.shape).__name__ == "Solid" and valid(b) and not b.exact and b.kind == "sweep-path"
    t, ss = tp(np.linspace(0, 4, 9), grid(0, 1, 21))
    assert brep_tools.max_distance(b.shape, s.evaluate(t, ss)) <= b.tolerance
    # Pappus-Guldin for a section kept normal to a planar path through its centroid: V = A L,
    # A = 4, L = int_0^1 sqrt(100 + pi^2 sin^2(pi s)) ds (Gauss-Legendre here)
    xg, wg = np.polynomial.legendre.leggauss(40)
    sg = 0.5 * (xg + 1)
    length = 0.5 * np.sum(wg * np.sqrt(100 + PI ** 2 * np.sin(PI * sg) ** 2))
    assert brep_tools.volume(b.shape) == pytest.approx(4 * length, rel=1e-5)


# -- thickening, solids on request, transforms -------------------------------------------------

# Thickened shapes carry the kernel's edge/vertex tolerance (Precision::Confusion = 1e-7) on the
# offset walls, so their volume is only meaningful to about area x 1e-7.
_CONFUSION = 1e-7


def test_thickened_cylinder_volume_on_the_analytic_normal_side(brep_tools):
    # Cylinder: Q_t x Q_phi = [L 0 0] x [0 -r sin phi  r cos phi] = -r L [0 cos phi sin phi]: inward,
    # so a positive thickness puts the material inside, a negative one outside
    r, length, t = 1.0, 2.0, 0.1
    for sign, expected in ((1, PI * (r ** 2 - (r - t) ** 2) * length), (-1, PI * ((r + t) ** 2 - r ** 2) * length)):
        b = build(ps.Cylinder(r, length), thickness=sign * t)
        assert type(b.shape).__name__ == "Solid" and valid(b)
        bound = brep_tools.area(b.shape) * _CONFUSION
        assert abs(brep_tools.volume(b.shape) - expected) < bound


def test_thickened_sphere_shell_is_hollow_outward_for_positive(brep_tools):
    # Sphere: Q_theta x Q_phi = r^2 sin(theta) [cos th, sin th cos ph, sin th sin ph]: outward
    r, t = 2.0, 0.25
    b = build(ps.Sphere(r), thickness=t)
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(4 / 3 * PI * ((r + t) ** 3 - r ** 3), rel=1e-10)
    b = build(ps.Torus(0.0, 3.0, 1.0, 1.0), thickness=-t)
    assert brep_tools.volume(b.shape) == pytest.approx(2 * PI ** 2 * 3.0 * (1 - (1 - t) ** 2), rel=1e-10)


def test_solid_false_gives_the_shell_of_a_closed_surface(brep_tools):
    b = build(ps.Sphere(1.0), solid=False)
    assert type(b.shape).__name__ in ("Shell", "Face")
    b = build(ps.Ellipsoid(1, 2, 3), solid=False)
    assert type(b.shape).__name__ in ("Shell", "Face")


def test_transformed_surfaces_rigid_keep_type_affine_exact(brep_tools):
    m = transforms.rotate_z(0.3) @ transforms.translate(1, 2, 3)
    s = ps.Sphere(1.5).transform(m)
    b = build(s)
    assert brep_tools.geom_types(b.shape) == ["Geom_SphericalSurface"]
    th, ph = tp(grid(0, PI, 5), grid(0, 2 * PI, 7))
    assert brep_tools.max_distance(b.shape, s.evaluate(th, ph)) < 1e-12 * 3
    s2 = ps.Cone(1.0, 2.0, 3.0).transform(transforms.scale(1.0, 2.0, 0.5))
    b2 = build(s2)
    assert b2.exact and b2.face_param is None
    t, ph = tp(grid(0, 1, 5), grid(0, 2 * PI, 9))
    assert brep_tools.max_distance(b2.shape, s2.evaluate(t, ph)) < 1e-12 * 10


def test_transformed_profile_revolution_about_an_arbitrary_axis(brep_tools):
    # an off-axis circle turned about an inclined axis: a torus, placed by Eq. 6-9
    axis_p, axis_d = np.array([1.0, 2.0, 3.0]), np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    prof = ps.Ellipse(0.5, 0.5, center=(0.0, 2.0, 0.0)).transform(transforms.rotate_x(0.0) @ transforms.translate(*axis_p))
    s = ps.Revolution(prof, axis_point=axis_p, axis_direction=axis_d)
    b = build(s, solid=False)
    t, ph = tp(grid(0, 2 * PI, 7), grid(0, 2 * PI, 7))
    assert brep_tools.max_distance(b.shape, s.evaluate(t, ph)) < 1e-12 * 10


def test_to_brep_is_build_shape():
    s = ps.Cylinder(1.0, 1.0)
    assert type(to_brep(s)).__name__ == type(build(s).shape).__name__ == "Face"


def test_closed_profile_including_its_axis_segment(brep_tools):
    # the segment on the axis revolves to nothing; it only closes the section: a cylinder solid
    b = build(ps.Revolution(ps.Polyline([[0, 0], [0, 1.5], [2, 1.5], [2, 0]], closed=True)))
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(PI * 1.5 ** 2 * 2, rel=1e-12)


def test_ruled_loft_between_closed_squares_is_a_pyramid_frustum(brep_tools):
    lo = ps.Polyline([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], closed=True)
    hi = ps.Polyline([[0.5, 0.5, 3], [1.5, 0.5, 3], [1.5, 1.5, 3], [0.5, 1.5, 3]], closed=True)
    b = build(ps.Ruled(lo, hi))
    assert b.exact and type(b.shape).__name__ == "Solid" and valid(b)
    a1, a2, h = 4.0, 1.0, 3.0
    assert brep_tools.volume(b.shape) == pytest.approx(h / 3 * (a1 + a2 + math.sqrt(a1 * a2)), rel=1e-12)


def test_mirrored_solid_is_turned_right_side_out(brep_tools):
    s = ps.Torus(0.0, 2.0, 0.5, 0.5).transform(transforms.scale(-1.0, 1.0, 1.0))
    b = build(s)
    assert type(b.shape).__name__ == "Solid" and valid(b)
    assert brep_tools.volume(b.shape) == pytest.approx(2 * PI ** 2 * 2.0 * 0.25, rel=1e-9)


def _boolean_valid(shape):
    from OCP.BRepAlgoAPI import BRepAlgoAPI_Check
    return BRepAlgoAPI_Check(shape.wrapped, True, True).IsValid()


def test_tube_along_an_arc_frenet_is_a_boolean_valid_solid(brep_tools):
    # circle r = 0.3 in the plane normal to the start tangent of a quarter circle of radius 3:
    # Pappus-Guldin V = pi r^2 * (3 pi / 2)
    r, big = 0.3, 3.0
    prof = ps.Ellipse(r, r).transform(transforms.rotate_y(PI / 2))        # circle in the yz plane at the origin
    path = ps.Ellipse(big, big, t_range=(-PI / 2, 0.0)).transform(transforms.translate(0, big, 0))  # starts at 0 along +x
    s = ps.PathSweep(prof, path, "frenet")
    b = build(s)
    assert type(b.shape).__name__ == "Solid" and valid(b) and _boolean_valid(b.shape)
    t, ss = tp(grid(0, 2 * PI, 9), grid(-PI / 2, 0.0, 9))
    assert brep_tools.max_distance(b.shape, s.evaluate(t, ss)) <= b.tolerance
    bound = brep_tools.area(b.shape) * b.tolerance  # a surface off by <= tol moves the volume by <= area * tol
    assert abs(brep_tools.volume(b.shape) - PI * r * r * big * PI / 2) <= bound


def test_closed_lofts_pass_the_boolean_check():
    sq0 = ps.Polyline([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], closed=True)
    sq1 = ps.Polyline([[0.5, 0.5, 3], [1.5, 0.5, 3], [1.5, 1.5, 3], [0.5, 1.5, 3]], closed=True)
    for s in (ps.Ruled(sq0, sq1), ps.Ruled(ps.Ellipse(1, 1), ps.Ellipse(2, 1, t_range=(0.5, 0.5 + 2 * PI),
                                                                         center=(0, 0, 3)))):
        b = build(s)
        assert type(b.shape).__name__ == "Solid" and valid(b) and _boolean_valid(b.shape)


def test_fitted_helicoid_stays_within_its_tolerance_on_a_dense_grid(brep_tools):
    # a two-turn helicoid (Ex. 6-4 shape), checked at 61 x 241 analytic parameters against the
    # B-spline at the same parameters (face_param is the identity for a fitted patch)
    s = ps.Sweep.helical(ps.Line([0, 0.5, 0], [0, 3, 0]), [0, 0, 0], [1, 0, 0], 4.0, 2.0)
    b = build(s)
    (g,) = brep_tools.geom_surfaces(b.shape)
    t, ss = grid(0, 1, 61), grid(0, 1, 241)
    tt, sss = tp(t, ss)
    uv = b.face_param(tt, sss).reshape(-1, 2)
    pts = np.array([brep_tools.xyz(g.Value(float(u), float(v))) for u, v in uv]).reshape(tt.shape + (3,))
    th = 2 * PI * 2.0 * sss
    rad = 0.5 + 2.5 * tt
    q = np.stack([4.0 * 2.0 * sss, rad * np.cos(th), rad * np.sin(th)], -1)
    assert np.max(np.linalg.norm(pts - q, axis=-1)) <= b.tolerance
    assert b.tolerance == pytest.approx(1e-6 * np.linalg.norm(np.ptp(q.reshape(-1, 3), axis=0)), rel=0.02)


def test_analytic_mug_module_builds_the_same_solid(brep_tools):
    from parasurf.analytic.surfaces.mug import MUG_VERTICES, mug
    np.testing.assert_allclose(np.asarray(MUG_VERTICES)[:, :2], _mug_profile(), atol=0)
    b = build(mug())
    assert type(b.shape).__name__ == "Solid" and valid(b) and b.exact
    from brep_helpers import revolution_face_volume
    mine = build(ps.Revolution(ps.BSplineCurve(_mug_profile(), degree=3), axis_direction=(0, 1, 0)))
    assert revolution_face_volume(b.shape) == pytest.approx(revolution_face_volume(mine.shape), rel=1e-13)
    assert revolution_face_volume(b.shape) > 0


@pytest.mark.parametrize("make, formula", [
    (lambda: ps.Sphere(2.0, center=(1.0, 2.0, 3.0)),
     lambda t, p: np.stack([1 + 2 * np.cos(t), 2 + 2 * np.sin(t) * np.cos(p), 3 + 2 * np.sin(t) * np.sin(p)], -1)),
    (lambda: ps.Cylinder(1.5, 2.0),
     lambda t, p: np.stack([2 * t, 1.5 * np.cos(p), 1.5 * np.sin(p)], -1)),
    (lambda: ps.Cone(1.0, 2.0, 3.0),
     lambda t, p: np.stack([3 * t, (1 + t) * np.cos(p), (1 + t) * np.sin(p)], -1)),
    (lambda: ps.Revolution(ps.Line([1, 1, 0], [3, 2, 0]), axis_direction=(-1, 0, 0), angle=2.0),
     # about -x, right-handed: y -> -z
     lambda t, p: np.stack([1 + 2 * t, (1 + t) * np.cos(p), -(1 + t) * np.sin(p)], -1)),
])
def test_face_param_of_elementary_revolutions(brep_tools, make, formula):
    s = make()
    b = build(s)
    (g,) = brep_tools.geom_surfaces(b.shape)
    (t0, t1), (p0, p1) = s.domain
    t, p = tp(grid(t0, t1, 6), grid(p0, p1, 9))
    uv = b.face_param(t, p).reshape(-1, 2)
    got = np.array([brep_tools.xyz(g.Value(float(u), float(v))) for u, v in uv]).reshape(t.shape + (3,))
    np.testing.assert_allclose(got, formula(t, p), atol=1e-12)


def _quarter_cylinder(r, length):
    """The rational quadratic x linear NURBS quarter cylinder of radius r from z = 0 to z = length
    (arc poles [r 0], [r r], [0 r] with weights 1, sqrt(2)/2, 1: exactly x^2 + y^2 = r^2)."""
    w = math.sqrt(0.5)
    net = np.array([[[r, 0, 0], [r, 0, length]], [[r, r, 0], [r, r, length]], [[0, r, 0], [0, r, length]]], float)
    return ps.BSplineSurface(net, degree_u=2, degree_v=1, weights=np.array([[1, 1], [w, w], [1, 1]]))


def test_thickened_spline_patch_has_no_offset_surface_and_records_its_fit(brep_tools):
    # Q_u x Q_v points away from the axis (u runs counter-clockwise along the arc, v up z), so
    # thickness t puts the material outside: V = (pi / 4) ((r + t)^2 - r^2) L.
    from OCP.BRep import BRep_Tool
    from OCP.Geom import Geom_OffsetSurface
    from OCP.TopoDS import TopoDS

    from parasurf.kernel import topo

    r, length, t = 10.0, 20.0, 1.5
    b = build(_quarter_cylinder(r, length), thickness=t)
    assert type(b.shape).__name__ == "Solid" and valid(b)
    surfaces = [BRep_Tool.Surface_s(TopoDS.Face_s(f)) for f in topo.faces(b.shape.wrapped)]
    assert len(surfaces) == 6 and not any(isinstance(g, Geom_OffsetSurface) for g in surfaces)
    assert not b.exact and 0 < b.tolerance <= 1e-9 * 40  # OFFSET_FIT times the size (diagonal < 40)
    assert any("offset face(s) fitted" in n for n in b.notes)
    expected = PI / 4 * ((r + t) ** 2 - r ** 2) * length
    bound = brep_tools.area(b.shape) * (_CONFUSION + b.tolerance)
    assert abs(brep_tools.volume(b.shape) - expected) < bound


def test_thickened_cylinder_stays_exact():
    # the offset of a cylinder is a cylinder: nothing is fitted
    b = build(ps.Cylinder(1.0, 2.0), thickness=0.1)
    assert b.exact and b.tolerance == 0.0
    assert not any("fitted" in n for n in b.notes)
