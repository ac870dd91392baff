"""STEP files from parasurf.export read by arris, a B-rep kernel that does not use OpenCascade.

arris 0.9.1 parses AP214/AP242 Part 21 itself, converts lengths to the unit asked for, and
integrates volume, area and centroid of what it read; it also reports the product names
and colours. Expected values are closed forms:

- cube of edge a: V = a^3, A = 6 a^2
- sphere of radius r: V = 4/3 pi r^3, A = 4 pi r^2
- torus of radii R, r: V = 2 pi^2 R r^2, A = 4 pi^2 R r
- cylinder r, h as rational B-spline faces (NurbsConvert): V = pi r^2 h, A = 2 pi r (r + h)
- prism of the B-spline face z = 0.1 x y over [0, 2]^2 swept by (0, 0, -1): V = 4 (the
  projected area times the sweep length), faces all B-spline after NurbsConvert.
"""
from __future__ import annotations

import math
from pathlib import Path

import build123d as bd
import numpy as np
import pytest
from OCP.BRepBuilderAPI import BRepBuilderAPI_NurbsConvert
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.gp import gp_Vec

from parasurf.io import export

arris = pytest.importorskip("arris")

PI = math.pi


from _shapes import bspline_face  # noqa: E402  (shared with the other export tests)


def nurbs(shape):
    return bd.Solid(BRepBuilderAPI_NurbsConvert(getattr(shape, "wrapped", shape), True).Shape())


def bspline_prism():
    return nurbs(BRepPrimAPI_MakePrism(bspline_face().wrapped, gp_Vec(0, 0, -1)).Shape())


CASES = {
    "box": (lambda: bd.Box(10, 10, 10), 1000.0, 600.0),
    "sphere": (lambda: bd.Solid.make_sphere(5), 4 / 3 * PI * 125, 4 * PI * 25),
    "torus": (lambda: bd.Solid.make_torus(20, 3), 2 * PI ** 2 * 20 * 9, 4 * PI ** 2 * 20 * 3),
    "nurbs_cylinder": (lambda: nurbs(bd.Solid.make_cylinder(4, 10)), PI * 16 * 10, 2 * PI * 4 * 14),
    "bspline_prism": (bspline_prism, 4.0, None),
}


def read(path: Path):
    model = arris.Model()
    result = model.read_step(path.read_text(), length_unit="mm")
    return model, result


# every unit and both schemas for every shape, without the full product of them
@pytest.mark.parametrize("unit, schema", [("mm", "AP214"), ("inch", "AP242"), ("m", "AP214"), ("inch", "AP214")])
@pytest.mark.parametrize("case", sorted(CASES))
def test_arris_volume_matches(tmp_path, case, unit, schema):
    make, volume, area = CASES[case]
    path = tmp_path / f"{case}.stp"
    report = export.export_step([(case, make(), (0.2, 0.4, 0.6))], path, unit=unit, schema=schema)
    model, result = read(path)
    assert len(result.solids) == 1
    (solid,) = result.solids
    assert solid.ok, solid.refusal
    props = model.mass_properties(solid.body)
    assert props.volume == pytest.approx(volume, rel=1e-6)
    assert props.volume == pytest.approx(report.items[0].volume, rel=1e-6)
    if area is not None:
        assert props.area == pytest.approx(area, rel=1e-6)


def test_arris_reads_names_colours_and_placements(tmp_path):
    path = tmp_path / "three.stp"
    items = [("bracket", bd.Box(10, 10, 10), (0.1, 0.5, 0.9)),
             ("ball", bd.Pos(40, 0, 0) * bd.Solid.make_sphere(5), (1.0, 0.0, 0.25)),
             ("ring", bd.Pos(0, 80, 0) * bd.Solid.make_torus(20, 3), (0.3, 0.3, 0.3))]
    export.export_step(items, path, unit="inch", schema="AP242")
    model, result = read(path)
    assert [p.name for p in result.products] == ["bracket", "ball", "ring"]
    for product, (_, _, rgb) in zip(result.products, items):
        np.testing.assert_allclose(product.colour, rgb, atol=1e-8)
    assert all(s.ok for s in result.solids) and len(result.solids) == 3
    by_product = [result.solids[p.solids[0]] for p in result.products]
    centroids = [model.mass_properties(s.body).centroid for s in by_product]
    np.testing.assert_allclose(centroids, [(0, 0, 0), (40, 0, 0), (0, 80, 0)], atol=1e-9)


def test_arris_volume_of_a_compound_item(tmp_path):
    two = bd.Compound([bd.Box(10, 10, 10), bd.Pos(20, 0, 0) * bd.Solid.make_sphere(2)])
    path = tmp_path / "two.stp"
    export.export_step([("two", two)], path, unit="m")
    model, result = read(path)
    vols = sorted(model.mass_properties(s.body).volume for s in result.solids)
    assert vols == pytest.approx(sorted([1000.0, 4 / 3 * PI * 8]), rel=1e-6)


def test_unsplit_sphere_is_refused_by_arris(tmp_path):
    # Why export_step splits closed faces by default: OCCT writes the single face of a full
    # sphere with a VERTEX_LOOP bound, which arris refuses. If arris learns to read it this
    # test fails and split_closed may become optional.
    path = tmp_path / "raw.stp"
    export.export_step(bd.Solid.make_sphere(5), path, split_closed=False)
    assert "VERTEX_LOOP" in path.read_text()
    _, result = read(path)
    assert not result.solids[0].ok


def test_arris_reads_the_brep_layers_sphere(tmp_path):
    # parasurf.brep's sphere is a left-handed spherical surface on a reversed face; split and
    # written without pcurves it reads back exactly in both kernels.
    brep = pytest.importorskip("parasurf.brep")
    import parasurf

    path = tmp_path / "sphere.stp"
    report = export.export_step([("sphere", brep.build(parasurf.Sphere(5.0)))], path, unit="inch", schema="AP242")
    assert report.split_closed
    model, result = read(path)
    (solid,) = result.solids
    assert solid.ok, solid.refusal
    props = model.mass_properties(solid.body)
    assert props.volume == pytest.approx(4 / 3 * PI * 125, rel=1e-6)
    assert props.area == pytest.approx(4 * PI * 25, rel=1e-6)


def test_arris_agrees_on_a_many_span_revolution(tmp_path):
    # The vase of test_export (here 7 spans: arris takes ~10 s on 19), whose exported
    # volume that test holds to its Pappus value; arris integrates it independently.
    from test_export import revolved_bspline

    solid, _, _ = revolved_bspline(10)
    path = tmp_path / "vase.stp"
    report = export.export_step([("vase", solid)], path, unit="inch")
    model, result = read(path)
    (s,) = result.solids
    assert s.ok, s.refusal
    assert model.mass_properties(s.body).volume == pytest.approx(report.items[0].volume, rel=1e-9)


# --------------------------------------------------------------------------- revolved conics

def _prolate_area(a: float, b: float) -> float:
    """Area of the prolate spheroid of semi-axes a > b (revolved about a): 2 pi b^2 (1 + a asin(e) / (b e))."""
    e = math.sqrt(1 - b * b / (a * a))
    return 2 * PI * b * b * (1 + a * math.asin(e) / (b * e))


def _revolved_area(y, dx, dy, t0: float, t1: float) -> float:
    """Area of the revolution about x of the meridian (x(t), y(t)): int 2 pi y |P'| dt (Pappus),
    by adaptive quadrature, independent of any kernel."""
    from scipy.integrate import quad
    return quad(lambda t: 2 * PI * y(t) * math.hypot(dx(t), dy(t)), t0, t1, epsabs=0, epsrel=1e-13)[0]


def test_arris_reads_the_brep_ellipsoid_of_revolution(tmp_path):
    # Eq. 6-3, a = 3, b = 1.5. As SURFACE_OF_REVOLUTION of an ELLIPSE arris refuses the split
    # faces ("pcurves jump"); export_step writes the exact rational B-spline form instead.
    brep = pytest.importorskip("parasurf.brep")
    import parasurf

    a, b = 3.0, 1.5
    path = tmp_path / "ellipsoid.stp"
    report = export.export_step([("ellipsoid", brep.build(parasurf.Ellipsoid(a, b), solid=True))], path)
    text = path.read_text()
    assert "SURFACE_OF_REVOLUTION" not in text and "RATIONAL_B_SPLINE_SURFACE" in text
    assert any("ellipse" in n and "exact rational B-spline" in n for n in report.notes)
    model, result = read(path)
    (solid,) = result.solids
    assert solid.ok, solid.refusal
    props = model.mass_properties(solid.body)
    assert props.volume == pytest.approx(4 / 3 * PI * a * b * b, rel=1e-9)
    assert props.area == pytest.approx(_prolate_area(a, b), rel=1e-9)


def test_arris_reads_the_brep_paraboloid_dish(tmp_path):
    # Eq. 6-5, a = 0.5, theta_max = 3: y^2 + z^2 = 4 a x, rim radius R = 2 a theta_max = 3 at
    # depth h = a theta_max^2 = 4.5; lateral area pi R / (6 h^2) ((R^2 + 4 h^2)^(3/2) - R^3).
    # As SURFACE_OF_REVOLUTION of a PARABOLA arris refuses it ("degenerate circle ... winds
    # 0.5 of a turn").
    brep = pytest.importorskip("parasurf.brep")
    import parasurf

    R, h = 3.0, 4.5
    path = tmp_path / "dish.stp"
    report = export.export_step([("dish", brep.build(parasurf.Paraboloid(0.5, 3.0), solid=False))], path, unit="inch")
    assert "SURFACE_OF_REVOLUTION" not in path.read_text()
    assert any("parabola" in n for n in report.notes)
    model, result = read(path)
    (sheet,) = result.solids
    assert sheet.ok, sheet.refusal
    assert model.body_kind(sheet.body) == "sheet"
    area = PI * R / (6 * h * h) * ((R * R + 4 * h * h) ** 1.5 - R ** 3)
    assert model.surface_properties(sheet.body).area == pytest.approx(area, rel=1e-9)


def test_arris_reads_the_brep_hyperboloid_sheet(tmp_path):
    # Eq. 6-6, a = b = 1, theta_max = 1.1: x = a sec t, y = b tan t (Eq. 4-14) revolved about x,
    # so x' = sec t tan t, y' = sec^2 t.
    brep = pytest.importorskip("parasurf.brep")
    import parasurf

    path = tmp_path / "hyperboloid.stp"
    export.export_step([("sheet", brep.build(parasurf.Hyperboloid(1.0, 1.0, 1.1), solid=False))], path)
    assert "SURFACE_OF_REVOLUTION" not in path.read_text()
    model, result = read(path)
    (sheet,) = result.solids
    assert sheet.ok, sheet.refusal
    area = _revolved_area(math.tan, lambda t: math.tan(t) / math.cos(t), lambda t: 1 / math.cos(t) ** 2, 0.0, 1.1)
    assert model.surface_properties(sheet.body).area == pytest.approx(area, rel=1e-9)


def test_arris_reads_a_thickened_spline_patch(tmp_path):
    # The NURBS quarter cylinder r = 10, L = 20 thickened outward by t = 1.5:
    # V = (pi / 4) ((r + t)^2 - r^2) L. Its offset side is a fitted B-spline (parasurf.brep),
    # so the file holds no OFFSET_SURFACE, which arris does not read.
    brep = pytest.importorskip("parasurf.brep")
    import parasurf

    r, length, t = 10.0, 20.0, 1.5
    w = math.sqrt(0.5)  # the arc [r 0], [r r], [0 r] with weights 1, sqrt(2)/2, 1 is exact
    net = np.array([[[r, 0, 0], [r, 0, length]], [[r, r, 0], [r, r, length]], [[0, r, 0], [0, r, length]]], float)
    patch = parasurf.BSplineSurface(net, degree_u=2, degree_v=1, weights=np.array([[1, 1], [w, w], [1, 1]]))
    built = brep.build(patch, thickness=t)
    path = tmp_path / "shell.stp"
    report = export.export_step([("shell", built)], path)
    assert "OFFSET_SURFACE" not in path.read_text()
    model, result = read(path)
    (solid,) = result.solids
    assert solid.ok, solid.refusal
    volume = model.mass_properties(solid.body).volume
    assert volume == pytest.approx(report.items[0].volume, rel=1e-9)
    assert volume == pytest.approx(PI / 4 * ((r + t) ** 2 - r ** 2) * length, rel=1e-6)
