"""kernel.props on the shapes that broke it: closed ruled shells, and the usual solids beside them.

A closed ruled shell (Eq. 6-43) between two circles is four quarter faces on ONE ring-shaped
B-spline surface. ShapeUpgrade_ShapeDivideContinuity re-based the first face on its segment and
left the others with an edge without a pcurve on theirs: the divided copy kept the area but
GProp returned one quarter's centroid, and ShapeDivideArea then lost most of the area (54180 of
188496). The references here are closed forms (2 pi r h, Pappus, the sine template of the mitre),
symmetry, or the analytic layer's own quadrature; never the integrator under test. The last tests
break the division on purpose and check that props() falls back to the undivided figures and says so.
"""
from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest
from OCP.BRepGProp import BRepGProp
from OCP.BRepTools import BRepTools
from OCP.gp import gp_Trsf, gp_Vec
from OCP.GProp import GProp_GProps
from OCP.TopLoc import TopLoc_Location

import parasurf as ps
from parasurf.brep import build
from parasurf.kernel import evaluate, props, topo

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

R, H = 100.0, 300.0


def _gprop(shape, volume=False):
    """GProp's undivided (mass, centroid (3,)) at Eps 1e-9: an independent, 1e-5-good reference."""
    g = GProp_GProps()
    (BRepGProp.VolumeProperties_s if volume else BRepGProp.SurfaceProperties_s)(topo.to_topods(shape), g, 1e-9)
    c = g.CentreOfMass()
    return g.Mass(), np.array([c.X(), c.Y(), c.Z()])


def _moved(shape, offset):
    trsf = gp_Trsf()
    trsf.SetTranslation(gp_Vec(*map(float, offset)))
    return topo.to_topods(shape).Moved(TopLoc_Location(trsf))


def _surface_moments(surface, n):
    """(area, area centroid (3,)) of an analytic surface by n x n Gauss-Legendre on every panel
    between its breakpoints (Eq. 6-13: dA = |Q_u x Q_v| du dv)."""
    x, w = np.polynomial.legendre.leggauss(n)
    rules = []
    for (lo, hi), inner in zip(surface.domain, surface.breakpoints()):
        edges = np.r_[lo, np.asarray(inner, dtype=float), hi]
        a, b = edges[:-1, None], edges[1:, None]
        rules.append(((((a + b) + (b - a) * x) / 2).ravel(), ((b - a) / 2 * w).ravel()))
    (us, wu), (vs, wv) = rules
    d = surface.grid_derivatives(us, vs)
    da = np.linalg.norm(np.cross(d.Qu, d.Qv), axis=-1) * np.outer(wu, wv)
    area = float(da.sum())
    return area, np.einsum("ij,ijk->k", da, surface.grid(us, vs)) / area


def _surface_reference(surface):
    """:func:`_surface_moments` at 48 points per panel, checked against 24 (it converged)."""
    coarse, fine = _surface_moments(surface, 24), _surface_moments(surface, 48)
    assert fine[0] == pytest.approx(coarse[0], rel=1e-12)
    assert np.allclose(fine[1], coarse[1], rtol=0, atol=1e-10 * np.linalg.norm(fine[1]))
    return fine


def _cylinder(solid):
    return build(ps.Ruled(ps.Ellipse(R, R), ps.Ellipse(R, R, center=(0, 0, H))), solid=solid).shape


@pytest.fixture(scope="module")
def ruled_shell():
    return _cylinder(False)


@pytest.fixture(scope="module")
def ruled_solid():
    return _cylinder("auto")


@pytest.fixture(scope="module")
def torus():
    # the circle of radius 2 about (3, 5) turned about the x axis (Eq. 6-4): R_c 5, r 2, centred at x = 3
    return build(ps.Torus(3.0, 5.0, 2.0, 2.0)).shape


#: a rational quadratic quarter circle of radius 50 (Eq. 5-83, 5-84) ruled along z over 120, thickened by 4
PATCH_R, PATCH_L, PATCH_T = 50.0, 120.0, 4.0


@pytest.fixture(scope="module")
def thick_patch():
    s = math.sqrt(0.5)
    net = [[[PATCH_R, 0, 0], [PATCH_R, 0, PATCH_L]], [[PATCH_R, PATCH_R, 0], [PATCH_R, PATCH_R, PATCH_L]],
           [[0, PATCH_R, 0], [0, PATCH_R, PATCH_L]]]
    patch = ps.BSplineSurface(net, degree_u=2, degree_v=1, weights=[[1, 1], [s, s], [1, 1]])
    return build(patch, thickness=PATCH_T)


def _quarter_tube(r1, r2, length):
    """Closed forms of the quarter of a thick tube r1 <= r <= r2, 0 <= theta <= pi/2, 0 <= z <= length:
    (volume, area, centroid); the quarter annulus has its centroid at 4 (r2^3 - r1^3) / (3 pi (r2^2 - r1^2))."""
    ring = math.pi / 4 * (r2 ** 2 - r1 ** 2)
    area = math.pi / 2 * (r1 + r2) * length + 2 * ring + 2 * (r2 - r1) * length
    c = 4 * (r2 ** 3 - r1 ** 3) / (3 * math.pi * (r2 ** 2 - r1 ** 2))
    return ring * length, area, np.array([c, c, length / 2])


def test_closed_ruled_shell_between_two_circles(ruled_shell):
    p = props.props(ruled_shell)
    assert topo.count(ruled_shell, "face") == 4 and p.volume is None
    assert p.area == pytest.approx(2 * math.pi * R * H, rel=1e-12)
    assert np.allclose(p.centroid, (0, 0, H / 2), rtol=0, atol=1e-9 * H)
    assert p.centroid_method == "quadrature"


def test_the_divided_shell_keeps_every_face(ruled_shell):
    # the colleague's symptom: after _spans one quarter's centroid, after _pieces 54180 of 188496
    exact = 2 * math.pi * R * H
    spans = props._spans(topo.to_topods(ruled_shell))
    pieces = props._pieces(spans, exact / props.AREA_PIECES)
    for shape in (spans, pieces):
        area, centre = _gprop(shape)
        assert area == pytest.approx(exact, rel=1e-9)
        assert np.allclose(centre, (0, 0, H / 2), rtol=0, atol=1e-9 * H)
    quarters = [_gprop(face)[0] for face in topo.faces(spans)]
    assert quarters == pytest.approx([exact / 4] * 4, rel=1e-9)
    # the input is not touched
    assert _gprop(ruled_shell)[0] == pytest.approx(exact, rel=1e-9)


def test_closed_ruled_solid_capped(ruled_solid):
    p = props.props(ruled_solid)
    assert p.volume == pytest.approx(math.pi * R * R * H, rel=1e-10)
    assert p.area == pytest.approx(2 * math.pi * R * H + 2 * math.pi * R * R, rel=1e-12)
    assert np.allclose(p.centroid, (0, 0, H / 2), rtol=0, atol=1e-9 * H)
    assert [v.method for v in (props.solid_volume(s) for s in topo.solids(ruled_solid))] == ["quadrature"]


def test_mitred_cylinder_sine_template():
    part = runpy.run_path(str(EXAMPLES / "flat_mitred_cylinder.py"))["PARTS"][0]
    p = props.props(build(part.surface, solid=False).shape)
    # lateral area 2 pi r L (the sine integrates to zero); centroid over t of height h = L + r sin t:
    # y = r^3 pi / (2 pi r L) = r^2 / (2 L), z = (1/2) mean(h^2) / L = (L^2 + r^2 / 2) / (2 L)
    assert p.area == pytest.approx(2 * math.pi * R * H, rel=1e-12)
    expected = (0.0, R * R / (2 * H), (H * H + R * R / 2) / (2 * H))
    assert np.allclose(p.centroid, expected, rtol=0, atol=1e-9 * H)


def test_rectangle_to_circle_ruled_shell():
    # 400 x 300 rectangle (a Polyline, one segment per quarter of w) to the circle r 100 at z 250;
    # the circle starts at -45 degrees so both reflections x -> -x, y -> -y map the rulings onto
    # rulings: the centroid is on the z axis
    a, b, h = 200.0, 150.0, 250.0
    rect = ps.Polyline([[a, -b, 0], [a, b, 0], [-a, b, 0], [-a, -b, 0]], closed=True)
    surface = ps.Ruled(rect, ps.Ellipse(R, R, t_range=(-math.pi / 4, 7 * math.pi / 4), center=(0, 0, h)))
    built = build(surface, solid=False)
    area, centre = _surface_reference(surface)
    assert abs(centre[0]) < 1e-9 * h and abs(centre[1]) < 1e-9 * h
    p = props.props(built.shape)
    # the B-rep is a fit within built.tolerance (5.6e-4 of a 600 part): the area moves by about the
    # deviation times the mean curvature (>= 1 / r here) times the area, the centroid by about the deviation
    assert not built.exact and built.tolerance < 1e-3
    assert p.area == pytest.approx(area, rel=2 * built.tolerance / R)
    assert np.allclose(p.centroid, centre, rtol=0, atol=built.tolerance)
    assert p.centroid_method == "quadrature"


def test_torus_by_pappus(torus):
    p = props.props(torus)
    rc, r = 5.0, 2.0
    assert p.area == pytest.approx(4 * math.pi ** 2 * rc * r, rel=1e-12)
    assert p.volume == pytest.approx(2 * math.pi ** 2 * rc * r * r, rel=1e-12)
    assert np.allclose(p.centroid, (3.0, 0.0, 0.0), rtol=0, atol=1e-12 * rc)


def _mug_height_centroid():
    """y of the mug's centroid by the disc integral of its profile, |int pi x^2 y y' dt| / |int pi x^2 y' dt|
    (a polynomial of degree 11 on each unit knot span: 8-point Gauss-Legendre is exact)."""
    profile = ps.mug_profile()
    x, w = np.polynomial.legendre.leggauss(8)
    t = (np.arange(22)[:, None] + (x + 1) / 2).ravel()
    wt = np.tile(w / 2, 22)
    q, dq = profile.evaluate(t), profile.derivative(t)
    return abs(np.sum(wt * q[:, 0] ** 2 * q[:, 1] * dq[:, 1])) / abs(np.sum(wt * q[:, 0] ** 2 * dq[:, 1]))


def test_mug():
    p = props.props(ps.to_brep(ps.mug()))
    # tests/analytic/test_mug.py: volume by Pappus and the divergence theorem, area by two quadratures
    assert p.volume == pytest.approx(6.41435268753667, rel=1e-9)
    assert p.area == pytest.approx(76.371677765538, rel=1e-9)
    assert p.centroid[1] == pytest.approx(_mug_height_centroid(), rel=1e-8)
    # on the axis: GProp's volume centroid is good to ~1e-6 there (absolute, the mug is 5 high)
    assert abs(p.centroid[0]) < 1e-5 and abs(p.centroid[2]) < 1e-5


def test_thickened_bspline_patch(thick_patch):
    volume, area, centre = _quarter_tube(PATCH_R, PATCH_R + PATCH_T, PATCH_L)
    p = props.props(thick_patch.shape)
    # the offset side is a fitted B-spline within thick_patch.tolerance (absolute)
    assert 0 < thick_patch.tolerance < 1e-6
    assert p.volume == pytest.approx(volume, abs=thick_patch.tolerance * area)
    assert p.area == pytest.approx(area, rel=1e-9)
    assert np.allclose(p.centroid, centre, rtol=0, atol=1e-9 * PATCH_L)


def test_compound_of_several_solids(ruled_solid, torus, thick_patch):
    parts = [(ruled_solid, (0, 0, 0)), (torus, (400, 0, 0)), (thick_patch.shape, (0, 400, 0))]
    compound = topo.compound([_moved(shape, offset) for shape, offset in parts])
    cylinder = (math.pi * R * R * H, 2 * math.pi * R * (H + R), np.array([0, 0, H / 2]))
    ring = (2 * math.pi ** 2 * 5 * 4, 4 * math.pi ** 2 * 5 * 2, np.array([403.0, 0, 0]))
    v, a, c = _quarter_tube(PATCH_R, PATCH_R + PATCH_T, PATCH_L)
    tube = (v, a, c + (0, 400, 0))
    figures = [cylinder, ring, tube]
    p = props.props(compound)
    total = sum(f[0] for f in figures)
    assert p.volume == pytest.approx(total, rel=1e-9)
    assert p.area == pytest.approx(sum(f[1] for f in figures), rel=1e-9)
    centre = sum(f[0] * f[2] for f in figures) / total
    assert np.allclose(p.centroid, centre, rtol=0, atol=1e-9 * 400)
    each = props.solid_props(compound)
    assert [s.volume for s in each] == pytest.approx([f[0] for f in figures], rel=1e-9)
    for s, f in zip(each, figures):
        assert np.allclose(s.centroid, f[2], rtol=0, atol=1e-9 * 400)


def test_a_trimmed_face_is_measured_over_its_pieces():
    # the lateral face of a build123d cylinder cut by the mitre plane z = 300 + y: not its whole UV
    # rectangle, so no quadrature; GProp over its pieces, area 2 pi r L as in the sine template
    import build123d as bd

    tall = bd.Cylinder(R, 3 * H, align=(bd.Align.CENTER, bd.Align.CENTER, bd.Align.MIN))
    mitre = bd.Plane(origin=(0, 0, H), z_dir=(0, -1, 1))
    leg = tall.split(mitre, keep=bd.Keep.BOTTOM)
    side = [f for f in topo.faces(leg) if evaluate.face_geometry(f).kind != "plane"]
    assert len(side) == 1
    measured = props.face_area(evaluate.face_geometry(side[0]))
    assert measured.method == "gprop-spans"
    assert measured.area == pytest.approx(2 * math.pi * R * H, rel=1e-11)


def _broken_division(monkeypatch):
    # the division as it was: no unshared copy, so faces on one surface lose their pcurves
    monkeypatch.setattr(props, "_unshared", lambda shape: shape)


def _no_quadrature_centroid(monkeypatch):
    # the pieces rule, as for a shape with a trimmed curved face
    monkeypatch.setattr(props, "_quadrature_props", lambda *args: None)


def _quarters_on_one_surface():
    """The lateral face of a cylinder r = R, h = H as four quarter faces trimmed on ONE non-periodic
    B-spline surface (how the builders made the closed ruled shell before each face got its own
    segment, brep/sheet.py Patch.face), sewn into a shell."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.Geom import Geom_CylindricalSurface, Geom_RectangularTrimmedSurface
    from OCP.GeomConvert import GeomConvert
    from OCP.gp import gp_Ax3

    from parasurf.brep import make

    ring = GeomConvert.SurfaceToBSplineSurface_s(
        Geom_RectangularTrimmedSurface(Geom_CylindricalSurface(gp_Ax3(), R), 0.0, 2 * math.pi, 0.0, H))
    quarters = [BRepBuilderAPI_MakeFace(ring, k * math.pi / 2, (k + 1) * math.pi / 2, 0.0, H, 1e-7).Face()
                for k in range(4)]
    return make.sew(quarters, 1e-7)


def test_a_broken_division_falls_back_to_the_undivided_figures(monkeypatch):
    shell = _quarters_on_one_surface()
    assert props.props(shell).area == pytest.approx(2 * math.pi * R * H, rel=1e-12)
    _broken_division(monkeypatch)
    _no_quadrature_centroid(monkeypatch)
    spanwise = props._spanwise(shell)
    assert not spanwise.divided and spanwise.method == "gprop-whole"
    assert spanwise.area_change == pytest.approx(props.UNDIVIDED_ERROR * spanwise.area)
    p = props.props(shell)
    assert p.centroid_method == "gprop-whole"
    # GProp's undivided centroid, right to its accuracy: not one quarter's (63.66, 63.66, 150)
    assert np.allclose(p.centroid, (0, 0, H / 2), rtol=0, atol=1e-6 * H)


def test_builders_give_each_face_its_own_surface(ruled_shell):
    """Faces of one sheet no longer share a surface (brep/sheet.py Patch.face): the division keeps
    every face, and each face is its whole surface (what a STEP reader rebuilds exactly)."""
    faces = topo.faces(ruled_shell)
    assert len(faces) == 4
    for face in faces:      # its UV rectangle is its surface's whole domain: no surface is shared by two
        geometry = evaluate.face_geometry(face)
        assert np.allclose(np.array(BRepTools.UVBounds_s(face)), np.array(geometry.surface.Bounds()), atol=1e-12)
    assert props._spanwise(topo.to_topods(ruled_shell)).divided


def test_a_lost_face_falls_back_to_the_undivided_figures(monkeypatch, torus):
    # a division that drops a face: the pieces' area no longer matches, the undivided figures are taken
    cut = props._pieces
    monkeypatch.setattr(props, "_pieces", lambda shape, size: topo.compound(topo.faces(cut(shape, size))[1:]))
    _no_quadrature_centroid(monkeypatch)
    spanwise = props._spanwise(topo.to_topods(torus))
    assert spanwise.method == "gprop-whole"
    assert spanwise.area == pytest.approx(4 * math.pi ** 2 * 10, rel=1e-6)
    assert spanwise.volume == pytest.approx(2 * math.pi ** 2 * 20, rel=1e-6)
    p = props.props(torus)
    assert p.centroid_method == "gprop-whole"
    assert np.allclose(p.centroid, (3.0, 0.0, 0.0), rtol=0, atol=1e-6)
    # a face measured over its pieces says it too
    for face in topo.faces(torus):
        assert props._spanwise(face).method == "gprop-whole"


def test_quadrature_centroid_of_an_open_cup_shell():
    """A cylinder shell r, h with its bottom disc and no lid (a cup): area 2 pi r h + pi r^2, centroid
    z = (2 pi r h . h/2) / area on the axis (the disc at z = 0). Curved and planar faces together."""
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder

    r, h = 3.0, 7.0
    solid = BRepPrimAPI_MakeCylinder(r, h).Shape()
    lid = max(topo.faces(solid), key=lambda f: evaluate.face_geometry(f).box[1][2]
              if evaluate.face_geometry(f).kind == "plane" else -1)
    cup = topo.compound([f for f in topo.faces(solid) if not f.IsSame(lid)])
    p = props.props(cup)
    area = 2 * math.pi * r * h + math.pi * r * r
    assert p.volume is None and p.centroid_method == "quadrature"
    assert p.area == pytest.approx(area, rel=1e-12)
    assert np.allclose(p.centroid, (0, 0, 2 * math.pi * r * h * h / 2 / area), rtol=0, atol=1e-12 * h)


def test_quadrature_centroid_of_a_moved_solid_matches_the_pieces_rule(monkeypatch, torus):
    """The torus moved to (40, -25, 13): centroid (43, -25, 13) by Pappus and symmetry; the pieces
    rule (GProp over 64 pieces, the previous method) agrees to its own accuracy."""
    moved = topo.to_topods(torus).Moved(TopLoc_Location(_translation(40.0, -25.0, 13.0)))
    p = props.props(moved)
    assert p.centroid_method == "quadrature"
    assert p.volume == pytest.approx(2 * math.pi ** 2 * 5.0 * 4.0, rel=1e-12)
    assert np.allclose(p.centroid, (43.0, -25.0, 13.0), rtol=0, atol=1e-11 * 50)
    _no_quadrature_centroid(monkeypatch)
    pieces = props.props(moved)
    assert pieces.centroid_method == "gprop-spans"
    assert np.allclose(pieces.centroid, p.centroid, rtol=0, atol=1e-8 * 50)


def _translation(x, y, z):
    t = gp_Trsf()
    t.SetTranslation(gp_Vec(x, y, z))
    return t
