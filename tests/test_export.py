"""Tests of parasurf.export: STEP (units, schemas, names, colours, validation properties,
re-import), STL and glTF, refusals of bad geometry and atomicity.

Expected values are closed forms (cube 10^3, sphere 4/3 pi r^3 and 4 pi r^2, torus
2 pi^2 R r^2 and 4 pi^2 R r) or read from the file text with regular expressions here,
independently of parasurf's own reader.
"""
from __future__ import annotations

import json
import math
import os
import re
import struct
from pathlib import Path

import build123d as bd
import numpy as np
import pytest
from OCP.BRep import BRep_Builder, BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeVertex
from OCP.gp import gp_Pln, gp_Pnt
from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Compound, TopoDS_Shape, TopoDS_Shell, TopoDS_Solid

import parasurf
from parasurf.errors import CheckFailed, KernelError
from parasurf.io import atomic, export, step
from parasurf.kernel import exchange, prepare, props
from parasurf.kernel import mesh as kernel_mesh

PI = math.pi
MM_PER = {"mm": 1.0, "inch": 25.4, "m": 1000.0}


# --------------------------------------------------------------------------- helpers

def files(folder: Path) -> list[str]:
    """Everything in a folder, hidden files (temporaries) included."""
    return sorted(p.name for p in folder.iterdir())


def step_floats(text: str, pattern: str) -> list[list[float]]:
    """Numbers of every match of ``pattern`` (one group holding comma-separated numbers)."""
    out = []
    for m in re.finditer(pattern, text, flags=re.S):
        out.append([float(x) for x in re.split(r"[,\s]+", m.group(1).strip()) if x])
    return out


def vertex_points(text: str) -> np.ndarray:
    """(n, 3) coordinates of the CARTESIAN_POINTs that VERTEX_POINTs refer to, as written."""
    pts = {int(k): v for k, v in re.findall(r"#(\d+)\s*=\s*CARTESIAN_POINT\(\s*'[^']*'\s*,\s*\(([^)]*)\)\s*\)", text, flags=re.S)}
    refs = [int(k) for k in re.findall(r"VERTEX_POINT\(\s*'[^']*'\s*,\s*#(\d+)\s*\)", text)]
    return np.array([[float(x) for x in pts[r].replace("\n", " ").split(",")] for r in refs])


from _shapes import bspline_face  # noqa: E402  (shared with the other export tests)


def nan_revolution_face() -> TopoDS_Shape:
    """A revolved face whose cubic profile has a NaN interior pole: its vertices (the
    profile's end points) are finite, only the swept curve's poles are not."""
    from OCP.Geom import Geom_BSplineCurve, Geom_SurfaceOfRevolution
    from OCP.gp import gp_Ax1, gp_Dir
    from OCP.TColgp import TColgp_Array1OfPnt

    poles = TColgp_Array1OfPnt(1, 4)
    for i, p in enumerate([(5, 0, 0), (6, 0, 1), (math.nan, 0, 2), (5, 0, 3)]):
        poles.SetValue(i + 1, gp_Pnt(*p))
    knots, mults = TColStd_Array1OfReal(1, 2), TColStd_Array1OfInteger(1, 2)
    for i in (1, 2):
        knots.SetValue(i, float(i - 1))
        mults.SetValue(i, 4)
    surf = Geom_SurfaceOfRevolution(Geom_BSplineCurve(poles, knots, mults, 3), gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)))
    return BRepBuilderAPI_MakeFace(surf, 0.0, 2 * PI, 0.0, 1.0, 1e-7).Face()


def zero_volume_solid() -> TopoDS_Solid:
    """A 'solid' whose only shell is one planar square: divergence-theorem volume 0."""
    face = bd.Face.make_rect(10, 10).wrapped
    builder = BRep_Builder()
    shell, solid = TopoDS_Shell(), TopoDS_Solid()
    builder.MakeShell(shell)
    builder.Add(shell, face)
    builder.MakeSolid(solid)
    builder.Add(solid, shell)
    return solid


def with_nan_vertex(shape) -> TopoDS_Compound:
    """A compound of a good shape and a vertex at (NaN, 0, 0)."""
    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    builder.Add(comp, shape.wrapped)
    builder.Add(comp, BRepBuilderAPI_MakeVertex(gp_Pnt(math.nan, 0.0, 0.0)).Vertex())
    return comp


@pytest.fixture
def cube():
    return bd.Box(10, 10, 10)


# --------------------------------------------------------------------------- units

@pytest.mark.parametrize("unit", ["mm", "inch", "m"])
def test_unit_round_trip_keeps_the_size(tmp_path, cube, unit):
    path = tmp_path / "cube.stp"
    report = export.export_step(cube, path, unit=unit)
    text = path.read_text()
    # The file declares its unit ...
    declared = {"mm": r"SI_UNIT\(\.MILLI\.,\.METRE\.\)", "m": r"LENGTH_UNIT\(\)\s*NAMED_UNIT\(\*\)\s*SI_UNIT\(\$,\.METRE\.\)",
                "inch": r"CONVERSION_BASED_UNIT\('INCH'"}[unit]
    assert re.search(declared, text)
    # ... and holds coordinates in it: the cube's corners are at +-5 mm.
    corners = vertex_points(text)
    assert corners.shape == (8, 3)
    np.testing.assert_allclose(np.abs(corners), 5.0 / MM_PER[unit], rtol=1e-11)
    # Re-read in millimetres by build123d's own importer: 1000 mm^3.
    back = bd.import_step(path)
    assert back.volume == pytest.approx(1000.0, rel=1e-9)
    assert report.unit == unit and report.items[0].volume == pytest.approx(1000.0, rel=1e-12)
    assert report.items[0].reimport.volume <= 1e-9


@pytest.mark.parametrize("unit", ["mm", "inch", "m"])
def test_centroid_property_is_in_file_units(tmp_path, unit):
    # OCCT writes XCAFDoc_Centroid unscaled into the file's geometric context; the export
    # compensates. The cube's centre is at (100, 50, 20) mm.
    path = tmp_path / "off.stp"
    export.export_step(bd.Pos(100, 50, 20) * bd.Box(10, 10, 10), path, unit=unit)
    (centre,) = step_floats(path.read_text(), r"CARTESIAN_POINT\(\s*'centre point'\s*,\s*\(([^)]*)\)\s*\)")
    np.testing.assert_allclose(centre, np.array([100.0, 50.0, 20.0]) / MM_PER[unit], rtol=1e-11)


def test_mm_and_inch_files_describe_the_same_solid(tmp_path):
    torus = bd.Solid.make_torus(20, 3)
    a = export.export_step(torus, tmp_path / "a.stp", unit="mm")
    b = export.export_step(torus, tmp_path / "b.stp", unit="inch")
    assert bd.import_step(tmp_path / "b.stp").volume == pytest.approx(bd.import_step(tmp_path / "a.stp").volume, rel=1e-9)
    assert a.items[0].volume == pytest.approx(2 * PI ** 2 * 20 * 9, rel=1e-9)
    assert b.items[0].reimport.volume <= 1e-9


# --------------------------------------------------------------------------- schemas

@pytest.mark.parametrize("schema, header", [("AP214", "AUTOMOTIVE_DESIGN"),
                                            ("AP242", "AP242_MANAGED_MODEL_BASED_3D_ENGINEERING")])
def test_schema_is_declared_and_reads_back(tmp_path, cube, schema, header):
    path = tmp_path / "c.stp"
    report = export.export_step([("c", cube), ("s", bd.Solid.make_sphere(5))], path, schema=schema)
    m = re.search(r"FILE_SCHEMA\s*\(\s*\(\s*'([^']*)'", path.read_text())
    assert m and m.group(1).startswith(header)
    assert report.schema == schema
    assert [it.name for it in report.items] == ["c", "s"]
    assert report.items[1].volume == pytest.approx(4 / 3 * PI * 125, rel=1e-9)
    assert all(it.reimport.volume <= 1e-9 for it in report.items)


# --------------------------------------------------------------------------- names, colours

def test_names_and_colours_are_in_the_file_and_read_back(tmp_path, cube):
    path = tmp_path / "nc.stp"
    items = [("bracket", cube, (0.1, 0.5, 0.9)),
             ("ball", bd.Pos(30, 0, 0) * bd.Solid.make_sphere(5), (1.0, 0.0, 0.25)),
             ("ring", bd.Pos(-60, 0, 0) * bd.Solid.make_torus(20, 3))]
    report = export.export_step(items, path)
    text = path.read_text()
    assert re.findall(r"PRODUCT\('([^']*)'", text) == ["bracket", "ball", "ring"]
    colours = step_floats(text, r"COLOUR_RGB\('[^']*',([^)]*)\)")
    expected = [(0.1, 0.5, 0.9), (1.0, 0.0, 0.25), export.DEFAULT_COLOR]
    for want in expected:  # sRGB values as given (12 digits; OCCT passes them through linear RGB)
        assert any(np.allclose(c, want, atol=1e-8) for c in colours), (want, colours)
    assert [it.color for it in report.items] == expected
    assert all(it.reimport.color <= 1e-8 for it in report.items)


def test_item_forms_and_overrides(tmp_path, cube):
    sphere = bd.Solid.make_sphere(5)
    part = parasurf.Part(name="globe", surface=parasurf.Sphere(5.0), color=(0.3, 0.2, 0.1))
    r = export.export_step([cube, ("named", sphere), ("rgb", sphere, (0, 1, 0)), (part, sphere)], tmp_path / "f.stp")
    assert [it.name for it in r.items] == ["item1", "named", "rgb", "globe"]
    default = export.DEFAULT_COLOR
    assert [it.color for it in r.items] == [default, default, (0.0, 1.0, 0.0), (0.3, 0.2, 0.1)]
    r = export.export_step([cube, sphere], tmp_path / "g.stp", names=["a", "b"], colors=[(1, 0, 0), (0, 0, 1)])
    assert [(it.name, it.color) for it in r.items] == [("a", (1.0, 0.0, 0.0)), ("b", (0.0, 0.0, 1.0))]
    labelled = bd.Box(1, 2, 3)
    labelled.label = "labelled"
    assert export.export_step(labelled, tmp_path / "h.stp").items[0].name == "labelled"
    # a bare TopoDS_Shape and a BrepBuild-like object with .shape
    assert export.export_step(cube.wrapped, tmp_path / "i.stp").items[0].volume == pytest.approx(1000, rel=1e-12)

    class Built:
        shape = sphere
    volume = export.export_step([Built()], tmp_path / "j.stp").items[0].volume
    assert volume == pytest.approx(4 / 3 * PI * 125, rel=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    ({"unit": "cm"}, "unit"), ({"schema": "AP203"}, "schema"), ({"tolerance": 0.0}, "tolerance"),
    ({"tolerance": math.nan}, "tolerance"), ({"verify": 1}, "verify"), ({"names": ["a", "b"]}, "names"),
    ({"colors": [(2, 0, 0)]}, "color"), ({"names": [""]}, "name"), ({"names": ["caf\u00e9"]}, "name"),
    ({"colors": [(0.1, 0.2)]}, "color"),
])
def test_bad_arguments_are_value_errors_before_writing(tmp_path, cube, kwargs, match):
    with pytest.raises(ValueError, match=match):
        export.export_step(cube, tmp_path / "x.stp", **kwargs)
    assert files(tmp_path) == []


def test_bad_items_are_value_errors(tmp_path, cube):
    for items, match in [([], "at least one"), ([42], r"items\[0\]"), ([("a", cube, (0, 0, 0), 4)], r"items\[0\]"),
                         ("name", "items")]:
        with pytest.raises(ValueError, match=match):
            export.export_step(items, tmp_path / "x.stp")
    part = parasurf.Part(name="alone", surface=parasurf.Sphere(5.0))
    with pytest.raises(ValueError, match=r"Part 'alone' alone.*\(part, shape\)"):
        export.export_step([part], tmp_path / "x.stp")
    with pytest.raises(ValueError, match="folder"):
        export.export_step(cube, tmp_path)
    assert files(tmp_path) == []


# --------------------------------------------------------------------------- validation properties

def test_validation_properties_are_written_for_every_item(tmp_path, cube):
    path = tmp_path / "vp.stp"
    r, R = 5.0, 20.0
    report = export.export_step([("cube", cube), ("ball", bd.Pos(40, 0, 0) * bd.Solid.make_sphere(r)),
                            ("ring", bd.Pos(0, 80, 0) * bd.Solid.make_torus(R, 3))], path, unit="inch")
    text = path.read_text()
    kinds = re.findall(r"PROPERTY_DEFINITION\('geometric validation property',\s*'([^']*)'", text)
    assert sorted(kinds) == sorted(["volume", "surface area", "centroid"] * 3)
    assert report.validation_properties == 9
    volumes = [v for (v,) in step_floats(text, r"VOLUME_MEASURE\(\s*([^)]*)\)")]
    areas = [a for (a,) in step_floats(text, r"AREA_MEASURE\(\s*([^)]*)\)")]
    # written in mm^3 / mm^2 with derived millimetre units, 12 significant digits
    assert re.search(r"DERIVED_UNIT_ELEMENT\(#\d+,3\.\)", text) and re.search(r"DERIVED_UNIT_ELEMENT\(#\d+,2\.\)", text)
    np.testing.assert_allclose(sorted(volumes), sorted([1000.0, 4 / 3 * PI * r ** 3, 2 * PI ** 2 * R * 9]), rtol=1e-10)
    np.testing.assert_allclose(sorted(areas), sorted([600.0, 4 * PI * r ** 2, 4 * PI ** 2 * R * 3]), rtol=1e-10)
    centres = step_floats(text, r"CARTESIAN_POINT\(\s*'centre point'\s*,\s*\(([^)]*)\)\s*\)")
    np.testing.assert_allclose(centres, [(0, 0, 0), (40 / 25.4, 0, 0), (0, 80 / 25.4, 0)], atol=1e-12)
    for it in report.items:  # OCCT's reader finds them again on the products
        assert it.reimport.file_volume <= 1e-10 and it.reimport.file_area <= 1e-10
        assert it.reimport.file_centroid <= 1e-10


def test_faces_shells_and_compounds(tmp_path):
    face = bd.Face.make_rect(10, 20)
    shell = bd.Shell(bd.Box(10, 10, 10).faces()[:3])
    two = bd.Compound([bd.Box(10, 10, 10), bd.Pos(20, 0, 0) * bd.Solid.make_sphere(2)])
    path = tmp_path / "mixed.stp"
    report = export.export_step([("face", face), ("shell", shell), ("two", two)], path, schema="AP242")
    f, s, t = report.items
    assert f.volume is None and f.area == pytest.approx(200.0, rel=1e-12) and f.n_solids == 0
    np.testing.assert_allclose(f.centroid, (0, 0, 0), atol=1e-12)
    assert s.volume is None and s.area == pytest.approx(300.0, rel=1e-12)
    assert t.n_solids == 2 and t.volume == pytest.approx(1000 + 4 / 3 * PI * 8, rel=1e-9)
    assert [sp.volume for sp in t.solids] == pytest.approx([1000.0, 4 / 3 * PI * 8], rel=1e-9)
    # centroid of the pair: volume-weighted mean of (0,0,0) and (20,0,0)
    np.testing.assert_allclose(t.centroid, (20 * (4 / 3 * PI * 8) / (1000 + 4 / 3 * PI * 8), 0, 0), atol=1e-9)
    kinds = re.findall(r"'geometric validation property',\s*'([^']*)'", path.read_text())
    assert kinds.count("volume") == 1 and kinds.count("surface area") == 3 and kinds.count("centroid") == 3
    assert all(it.reimport.area <= 1e-9 for it in report.items)


def test_report_to_dict_is_json(tmp_path, cube):
    report = export.export_step([("a", cube), ("f", bd.Face.make_rect(1, 1))], tmp_path / "r.stp")
    d = report.to_dict()
    again = json.loads(json.dumps(d))
    assert again["path"] == str(tmp_path / "r.stp") and again["unit"] == "mm" and again["schema"] == "AP214"
    assert again["bytes"] == (tmp_path / "r.stp").stat().st_size
    assert again["items"][0]["volume"] == pytest.approx(1000.0)
    assert again["items"][1]["volume"] is None
    assert set(again["items"][0]["reimport"]) == {"volume", "area", "centroid", "file_volume", "file_area",
                                                  "file_centroid", "color"}


def test_input_is_not_modified(tmp_path):
    sphere = bd.Pos(3, 4, 5) * bd.Solid.make_sphere(5)
    before = (len(sphere.faces()), sphere.wrapped.Location().Transformation().TranslationPart().Coord())
    export.export_step(sphere, tmp_path / "s.stp")
    export.export_stl(sphere, tmp_path / "s.stl")
    export.export_gltf(sphere, tmp_path / "s.glb")
    assert (len(sphere.faces()), sphere.wrapped.Location().Transformation().TranslationPart().Coord()) == before
    face = sphere.faces()[0].wrapped
    assert BRep_Tool.Triangulation_s(face, TopLoc_Location()) is None  # meshing happened on a copy


# --------------------------------------------------------------------------- refusals

@pytest.mark.parametrize("bad, match", [
    (lambda: TopoDS_Shape(), "null shape"),
    (lambda: bd.Vertex(1, 2, 3), "with faces, got one with none"),
    (lambda: bd.Edge.make_line((0, 0, 0), (1, 0, 0)), "with faces, got one with none"),
    (zero_volume_solid, "solid 0 has volume"),
    (lambda: with_nan_vertex(bd.Box(1, 1, 1)), "finite geometry.*vertex"),
    (lambda: bspline_face(nan_at=(1, 1)), "finite geometry.*non-finite poles"),
    (nan_revolution_face, "finite geometry.*non-finite poles"),
    (lambda: BRepBuilderAPI_MakeFace(gp_Pln()).Face(), "finite geometry.*bounding box"),
])
def test_refusals_name_the_item_and_write_nothing(tmp_path, cube, bad, match):
    shape = bad()
    for call in (lambda: export.export_step([("good", cube), ("culprit", shape)], tmp_path / "x.stp"),
                 lambda: export.export_gltf([("good", cube), ("culprit", shape)], tmp_path / "x.glb")):
        with pytest.raises(ValueError, match=rf"items\[1\] \('culprit'\).*{match}"):
            call()
    with pytest.raises(ValueError, match=match):
        export.export_stl(shape, tmp_path / "x.stl")
    assert files(tmp_path) == []


def test_inside_out_solid_is_refused(tmp_path):
    inverted = bd.Solid(bd.Solid.make_sphere(5).wrapped.Reversed())
    with pytest.raises(ValueError, match="inside-out"):
        export.export_step([("inv", inverted)], tmp_path / "x.stp")
    assert files(tmp_path) == []


def test_good_bspline_face_exports(tmp_path):
    face = bspline_face()
    report = export.export_step([("patch", face)], tmp_path / "p.stp", unit="inch")
    # area of z = 0.1 x y over [0,2]^2, by 2-D Gauss-Legendre here (independent of OCCT)
    g, w = np.polynomial.legendre.leggauss(40)
    x, y = np.meshgrid(g + 1, g + 1)
    area = float(np.sum(np.outer(w, w) * np.sqrt(1 + (0.1 * y) ** 2 + (0.1 * x) ** 2)))
    assert report.items[0].area == pytest.approx(area, rel=1e-9)
    assert report.items[0].reimport.area <= 1e-9


def test_text_scan_finds_non_finite_tokens_outside_strings():
    step.scan_non_finite(b"#1 = PRODUCT('infinite NaN part','x','',(#2));", "t")  # names may say so
    for bad in (b"#1 = CARTESIAN_POINT('',(NAN,0.,0.));", b"#1 = CARTESIAN_POINT('',(0.,-inf,0.));",
                b"#1 = CARTESIAN_POINT('',(1.#INF,0.,0.));", b"#1 = X(Infinity);"):
        with pytest.raises(CheckFailed, match="non-finite"):
            step.scan_non_finite(bad, "t")


# --------------------------------------------------------------------------- atomicity

def test_verification_failure_leaves_no_file(tmp_path, cube, monkeypatch):
    def broken(tmp):
        assert Path(tmp).exists() and Path(tmp).parent == tmp_path  # the temporary is in the target folder
        raise CheckFailed("injected")
    monkeypatch.setattr(step, "_reread_step", broken)
    with pytest.raises(CheckFailed, match="injected"):
        export.export_step(cube, tmp_path / "c.stp")
    assert files(tmp_path) == []


def test_reimport_mismatch_is_check_failed(tmp_path, cube, monkeypatch):
    real = step._reread_step

    def shrunk(tmp):  # the file "comes back" 1 % smaller in volume
        back = real(tmp)
        p = back[0].props
        return [back[0].__class__(**{**back[0].__dict__, "props": p.__class__(p.volume * 0.99, p.area, p.centroid)})]
    monkeypatch.setattr(step, "_reread_step", shrunk)
    with pytest.raises(CheckFailed, match="re-imported volume differs"):
        export.export_step(cube, tmp_path / "c.stp")
    assert files(tmp_path) == []


def test_existing_target_survives_a_failure(tmp_path, cube, monkeypatch):
    target = tmp_path / "c.stp"
    target.write_bytes(b"previous contents")
    monkeypatch.setattr(step, "_reread_step", lambda tmp: (_ for _ in ()).throw(CheckFailed("injected")))
    with pytest.raises(CheckFailed):
        export.export_step(cube, target)
    assert target.read_bytes() == b"previous contents"
    assert files(tmp_path) == ["c.stp"]
    monkeypatch.undo()
    export.export_step(cube, target)  # and a good export replaces it whole
    assert target.read_text().startswith("ISO-10303-21;")
    assert files(tmp_path) == ["c.stp"]


def test_non_finite_text_is_never_renamed(tmp_path, cube, monkeypatch):
    real = exchange.step_bytes
    monkeypatch.setattr(exchange, "step_bytes", lambda *a, **k: real(*a, **k).replace(b"(0.,0.,1.)", b"(0.,0.,NAN)", 1))
    with pytest.raises(CheckFailed, match="non-finite"):
        export.export_step(cube, tmp_path / "c.stp")
    assert files(tmp_path) == []


def test_missing_folder_and_folder_that_is_a_file(tmp_path, cube):
    # issue 8: a missing folder whose parent exists is made; deeper, or a file in the way, is a
    # ValueError naming the path (never an OSError naming the hidden temporary file)
    with pytest.raises(ValueError, match=r"nowhere.*is missing, and so is its parent"):
        export.export_step(cube, tmp_path / "nowhere" / "deeper" / "c.stp")
    (tmp_path / "plain").write_text("x")
    for call in (export.export_step, export.export_stl, export.export_gltf):
        with pytest.raises(ValueError, match=r"'.*plain' of .* is a file, not a folder"):
            call(cube, tmp_path / "plain" / "c.glb")
    assert files(tmp_path) == ["plain"]


@pytest.mark.parametrize("write", ["step", "stl", "gltf"])
def test_a_missing_folder_is_made_when_its_parent_exists(tmp_path, cube, monkeypatch, write):
    # the README's snippet, ps.export_step([("cone", shape)], "out/cone.step", unit="mm"), in a fresh folder
    monkeypatch.chdir(tmp_path)
    name = {"step": "out/c.step", "stl": "out/c.stl", "gltf": "out/c.glb"}[write]
    report = getattr(parasurf, f"export_{write}")([("c", cube)], name)
    assert (tmp_path / name).is_file() and files(tmp_path / "out") == [name[4:]]
    assert Path(report.path).resolve() == (tmp_path / name).resolve()


def test_a_refused_item_leaves_no_new_folder(tmp_path):
    with pytest.raises(ValueError, match="null shape"):
        export.export_step(TopoDS_Shape(), tmp_path / "out" / "c.step")
    assert not (tmp_path / "out").exists()


def test_unwritable_folder_simulated(tmp_path, cube, monkeypatch):
    # Tests may run as root, which chmod cannot stop; the refusal a read-only folder gives
    # is injected where the temporary file is created.
    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied", str(tmp_path))
    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)
    for call in (lambda: export.export_step(cube, tmp_path / "c.stp"),
                 lambda: export.export_stl(cube, tmp_path / "c.stl"),
                 lambda: export.export_gltf(cube, tmp_path / "c.glb")):
        with pytest.raises(PermissionError):
            call()
    assert files(tmp_path) == []


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes into read-only folders")
def test_unwritable_folder_real(tmp_path, cube):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(PermissionError):
            export.export_step(cube, ro / "c.stp")
        assert files(ro) == []
    finally:
        ro.chmod(0o700)


def test_mesh_write_failure_leaves_nothing(tmp_path, cube, monkeypatch):
    def half_written(meshed, tmp):
        Path(tmp).write_bytes(b"\0" * 80 + struct.pack("<I", 10))  # header promises 10 triangles, has none
    monkeypatch.setattr(kernel_mesh, "write_stl", half_written)
    with pytest.raises(CheckFailed, match="STL"):
        export.export_stl(cube, tmp_path / "c.stl")
    assert files(tmp_path) == []


def test_finished_file_permissions_follow_umask(tmp_path, cube):
    path = tmp_path / "c.stp"
    export.export_step(cube, path)
    assert path.stat().st_mode & 0o777 == 0o666 & ~atomic.UMASK


# --------------------------------------------------------------------------- STL

def torus_residual(pts: np.ndarray, R: float, r: float) -> np.ndarray:
    """Distance of points (n, 3) from the torus surface (axis z, radii R, r)."""
    rho = np.hypot(pts[:, 0], pts[:, 1])
    return np.abs(np.hypot(rho - R, pts[:, 2]) - r)


def test_stl_torus_vertices_lie_on_the_torus(tmp_path):
    R, r, defl = 20.0, 3.0, 0.01
    path = tmp_path / "t.stl"
    report = export.export_stl(bd.Solid.make_torus(R, r), path, tolerance=defl, angular_tolerance=0.1)
    data = path.read_bytes()
    (n,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * n and n == report.triangles > 0
    rec = np.frombuffer(data, dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")], offset=84)
    pts = rec["v"].reshape(-1, 3).astype(np.float64)
    # vertices lie on the surface up to float32 rounding (~ 23 * 2^-24)
    assert torus_residual(pts, R, r).max() < 1e-5
    # triangle centroids lie within the chord deflection of it
    assert torus_residual(rec["v"].astype(np.float64).mean(axis=1), R, r).max() <= defl
    np.testing.assert_allclose(report.mesh_bbox, [(-23, -23, -3), (23, 23, 3)], atol=defl)
    # the mesh encloses nearly the torus volume (divergence theorem over triangles)
    v = rec["v"].astype(np.float64)
    vol = np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6
    assert vol == pytest.approx(2 * PI ** 2 * R * r * r, rel=5e-3)


def test_stl_accepts_items_and_defaults(tmp_path, cube):
    report = export.export_stl([("a", cube), bd.Pos(20, 0, 0) * bd.Solid.make_sphere(2)], tmp_path / "two.stl")
    assert report.deflection == pytest.approx(1e-3 * math.dist((-5, -5, -5), (5, 5, 5)), rel=1e-6)
    assert report.triangles >= 12
    with pytest.raises(ValueError, match="angular_tolerance"):
        export.export_stl(cube, tmp_path / "x.stl", angular_tolerance=4.0)
    with pytest.raises(ValueError, match="tolerance"):
        export.export_stl(cube, tmp_path / "x.stl", tolerance=-1)
    assert files(tmp_path) == ["two.stl"]


def test_stl_reader_refuses_malformed():
    with pytest.raises(ValueError):
        export.read_stl_binary(b"short")
    with pytest.raises(ValueError):
        export.read_stl_binary(b"\0" * 80 + struct.pack("<I", 1) + b"\0" * 10)


# --------------------------------------------------------------------------- glTF

def glb_json(data: bytes) -> dict:
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, length) == (b"glTF", 2, len(data))
    clen, ctype = struct.unpack_from("<I4s", data, 12)
    assert ctype == b"JSON"
    return json.loads(data[20:20 + clen])


def test_gltf_is_metres_y_up_named_and_coloured(tmp_path):
    R, r, defl = 20.0, 3.0, 0.02
    path = tmp_path / "t.glb"
    report = export.export_gltf([("ring", bd.Solid.make_torus(R, r), (0.5, 0.25, 1.0)),
                            ("cube", bd.Pos(100, 0, 0) * bd.Box(10, 20, 30))], path, tolerance=defl)
    doc = glb_json(path.read_bytes())
    assert {n["name"] for n in doc["nodes"]} >= {"ring", "cube"}
    # linear base colours of the sRGB inputs (sRGB decoding, IEC 61966-2-1)
    lin = lambda c: c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4  # noqa: E731
    factors = [m["pbrMetallicRoughness"]["baseColorFactor"][:3] for m in doc["materials"]]
    assert any(np.allclose(f, [lin(0.5), lin(0.25), lin(1.0)], atol=1e-6) for f in factors)
    got = export.read_glb(path.read_bytes())
    assert got["triangles"] == report.triangles > 0
    # cube 10 x 20 x 30 mm at x = 100 mm: (x, y, z) mm -> (x, z, -y) m
    pts = got["positions"]
    cube_pts = pts[pts[:, 0] > 0.05]
    np.testing.assert_allclose(cube_pts.min(axis=0), [0.095, -0.015, -0.010], atol=1e-7)
    np.testing.assert_allclose(cube_pts.max(axis=0), [0.105, 0.015, 0.010], atol=1e-7)
    ring = pts[pts[:, 0] < 0.05] * 1000.0
    ring_zup = np.stack([ring[:, 0], -ring[:, 2], ring[:, 1]], axis=1)
    assert torus_residual(ring_zup, R, r).max() < 1e-4
    np.testing.assert_allclose(report.mesh_bbox, [(-0.023, -0.015, -0.023), (0.105, 0.015, 0.023)], atol=1e-5)


def test_gltf_refuses_text_gltf_path(tmp_path, cube):
    with pytest.raises(ValueError, match="glb"):
        export.export_gltf(cube, tmp_path / "c.gltf")
    assert files(tmp_path) == []


def test_gltf_check_failure_leaves_nothing(tmp_path, cube, monkeypatch):
    real = kernel_mesh.write_glb

    def truncated(entries, tmp):
        real(entries, tmp)
        data = Path(tmp).read_bytes()
        Path(tmp).write_bytes(data[:-8])
    monkeypatch.setattr(kernel_mesh, "write_glb", truncated)
    with pytest.raises(CheckFailed, match="glTF"):
        export.export_gltf(cube, tmp_path / "c.glb")
    assert files(tmp_path) == []


def test_lazy_names_on_the_package():
    assert parasurf.export_step is export.export_step
    assert parasurf.export_stl is export.export_stl and parasurf.export_gltf is export.export_gltf


# --------------------------------------------------------------------------- closed faces

def test_full_sphere_is_written_with_split_faces(tmp_path):
    report = export.export_step(bd.Solid.make_sphere(5), tmp_path / "s.stp")
    assert report.split_closed and report.pcurves and report.items[0].n_faces == 2 and report.notes == ()
    assert "VERTEX_LOOP" not in (tmp_path / "s.stp").read_text()
    assert report.items[0].volume == pytest.approx(4 / 3 * PI * 125, rel=1e-9)
    nothing_to_split = export.export_step(bd.Box(1, 2, 3), tmp_path / "b.stp")
    assert not nothing_to_split.split_closed


def test_first_way_of_writing_that_verifies_is_kept(tmp_path, monkeypatch):
    real, calls = step._reread_step, []

    def first_fails(tmp):
        calls.append(tmp)
        if len(calls) == 1:
            raise CheckFailed("injected into the first attempt")
        return real(tmp)
    monkeypatch.setattr(step, "_reread_step", first_fails)
    report = export.export_step(bd.Solid.make_sphere(5), tmp_path / "s.stp")
    assert len(calls) == 2 and report.split_closed and not report.pcurves
    assert report.notes[0].startswith("split_closed=True, pcurves=True did not verify") and "injected" in report.notes[0]
    assert files(tmp_path) == ["s.stp"]
    assert report.items[0].reimport.volume <= 1e-9


def test_every_way_failing_is_check_failed_naming_them(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(step, "_reread_step", lambda tmp: calls.append(tmp) or (_ for _ in ()).throw(CheckFailed("no")))
    with pytest.raises(CheckFailed, match="other ways of writing failed too.*split_closed=False, pcurves=True"):
        export.export_step(bd.Solid.make_sphere(5), tmp_path / "s.stp")
    assert len(calls) == 4 and files(tmp_path) == []
    calls.clear()
    with pytest.raises(CheckFailed):
        export.export_step(bd.Box(1, 1, 1), tmp_path / "b.stp", pcurves=False)  # nothing to split, one way
    assert len(calls) == 1 and files(tmp_path) == []


def test_brep_sphere_round_trips(tmp_path):
    brep = pytest.importorskip("parasurf.brep")
    built = brep.build(parasurf.Sphere(5.0))
    report = export.export_step([built], tmp_path / "s.stp", unit="inch")
    assert report.split_closed and not report.pcurves and len(report.notes) == 1
    assert report.items[0].volume == pytest.approx(4 / 3 * PI * 125, rel=1e-9)
    assert report.items[0].reimport.volume <= 1e-9
    assert bd.import_step(tmp_path / "s.stp").volume == pytest.approx(4 / 3 * PI * 125, rel=1e-9)
    # With pcurves OCCT 7.9.3 reads the split faces back as two full spheres (twice the
    # volume); the verification catches that and the file is written unsplit instead.
    with_pcurves = export.export_step([built], tmp_path / "p.stp", pcurves=True)
    assert not with_pcurves.split_closed and with_pcurves.pcurves and "did not verify" in with_pcurves.notes[0]
    assert with_pcurves.items[0].reimport.volume <= 1e-9
    assert "PCURVE" not in (tmp_path / "s.stp").read_text()
    export.export_step(bd.Box(1, 2, 3), tmp_path / "b.stp", pcurves=True)
    assert "PCURVE" in (tmp_path / "b.stp").read_text()


def test_brep_paraboloid_round_trips(tmp_path):
    # Written without pcurves, OCCT 7.9.3 reads this open paraboloid back with its centroid
    # 1.7 % off; the default tries pcurves first and keeps the file that verifies.
    brep = pytest.importorskip("parasurf.brep")
    built = brep.build(parasurf.Paraboloid(0.5, 3.0), solid=False)
    report = export.export_step([("paraboloid", built)], tmp_path / "p.stp", unit="m")
    assert report.pcurves and report.items[0].volume is None
    # the split edge is a B-spline fitted to 1e-5 by ShapeUpgrade, so the re-read face is
    # trimmed a little differently: centroid 1.4e-7 of the size, within the default 1e-6
    assert report.items[0].reimport.area <= 1e-9 and report.items[0].reimport.centroid <= report.tolerance
    # The file holds the dish's exact rational B-spline form (arris refuses the revolved
    # parabola); build123d's own .area (OCCT's whole-face Gauss integration) misses such a
    # face by 7e-4, so the plain re-read is measured with _step.props (faces cut at knots).
    back = bd.import_step(tmp_path / "p.stp")
    assert props.props(back.wrapped).area == pytest.approx(report.items[0].area, rel=1e-9)
    R, h = 3.0, 4.5  # rim radius 2 a theta_max, depth a theta_max^2
    assert report.items[0].area == pytest.approx(PI * R / (6 * h * h) * ((R * R + 4 * h * h) ** 1.5 - R ** 3),
                                                 rel=1e-9)


def revolved_bspline(n: int = 22):
    """A solid revolved about z from a cubic B-spline profile of ``n`` poles (n - 3 spans)
    r(t), z(t) closed by the axis; returns the shape and the profile's (poles, knots)."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeRevol
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Ax1, gp_Dir
    from OCP.TColgp import TColgp_Array1OfPnt

    z = np.linspace(0.0, 50.0, n)
    r = 10.0 + 3.0 * np.sin(z / 5.0)
    poles = TColgp_Array1OfPnt(1, n)
    for i in range(n):
        poles.SetValue(i + 1, gp_Pnt(float(r[i]), 0.0, float(z[i])))
    inner = n - 3 + 1  # distinct knots of a clamped cubic
    knots, mults = TColStd_Array1OfReal(1, inner), TColStd_Array1OfInteger(1, inner)
    for i in range(inner):
        knots.SetValue(i + 1, float(i))
        mults.SetValue(i + 1, 4 if i in (0, inner - 1) else 1)
    curve = Geom_BSplineCurve(poles, knots, mults, 3)
    a, b, c, d = gp_Pnt(0, 0, 0), gp_Pnt(float(r[0]), 0, 0), gp_Pnt(float(r[-1]), 0, 50.0), gp_Pnt(0, 0, 50.0)
    wire = BRepBuilderAPI_MakeWire()
    for e in (BRepBuilderAPI_MakeEdge(a, b).Edge(), BRepBuilderAPI_MakeEdge(curve).Edge(),
              BRepBuilderAPI_MakeEdge(c, d).Edge(), BRepBuilderAPI_MakeEdge(d, a).Edge()):
        wire.Add(e)
    face = BRepBuilderAPI_MakeFace(wire.Wire(), True).Face()
    solid = BRepPrimAPI_MakeRevol(face, gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2 * PI).Shape()
    full_knots = np.concatenate([[0.0] * 3, np.arange(inner, dtype=float), [inner - 1.0] * 3])
    return solid, np.stack([r, z], axis=1), full_knots


def test_properties_are_accurate_on_many_span_revolutions(tmp_path):
    # OCCT integrates a whole face as one patch: on this 19-span profile its adaptive volume
    # (Eps 1e-9) is 3.3e-7 off and its default 7.1e-4; export integrates over knot spans and
    # small pieces and meets the Pappus volume computed here to 2e-16.
    from scipy.interpolate import BSpline

    solid, rz, knots = revolved_bspline()
    spline = BSpline(knots, rz, 3)
    g, w = np.polynomial.legendre.leggauss(8)  # exact for the degree-8 integrand r^2 z'
    spans = np.unique(knots)
    t = ((spans[:-1, None] + spans[1:, None]) + (spans[1:, None] - spans[:-1, None]) * g) / 2
    jac = (spans[1:, None] - spans[:-1, None]) / 2
    p, dp = spline(t), spline.derivative()(t)
    volume = PI * float(np.sum(w * jac * p[..., 0] ** 2 * dp[..., 1]))  # Pappus: pi * int r^2 dz
    report = export.export_step([("vase", solid)], tmp_path / "vase.stp", unit="inch")
    assert report.items[0].volume == pytest.approx(volume, rel=1e-9)
    assert report.items[0].reimport.volume <= 1e-9
    # the validation property in the file is the accurate value too
    (written,) = [v for (v,) in step_floats((tmp_path / "vase.stp").read_text(), r"VOLUME_MEASURE\(\s*([^)]*)\)")]
    assert written == pytest.approx(volume, rel=1e-10)


def test_revolved_conics_are_written_as_exact_rational_bsplines(tmp_path):
    # An ellipsoid of revolution (a = 3, b = 1.5): V = 4/3 pi a b^2. The file holds the
    # rational B-spline form (for readers outside OpenCascade, see test_export_arris); the
    # re-import check holds it to the exact shape's properties, and the sampled distance
    # of the converted faces to the ellipse's surface of revolution is at rounding level.
    brep = pytest.importorskip("parasurf.brep")

    a, b = 3.0, 1.5
    built = brep.build(parasurf.Ellipsoid(a, b), solid=True)
    report = export.export_step([("ellipsoid", built)], tmp_path / "e.stp")
    text = (tmp_path / "e.stp").read_text()
    assert "SURFACE_OF_REVOLUTION" not in text and "ELLIPSE" not in text.split("ADVANCED_FACE")[1]
    (note,) = [n for n in report.notes if "exact rational B-spline" in n]
    deviation = float(note.split("largest distance to the original surface ")[1].split(" mm")[0])
    assert deviation <= 1e-12 * a
    assert report.items[0].volume == pytest.approx(4 / 3 * PI * a * b * b, rel=1e-9)
    assert report.items[0].reimport.volume <= 1e-9 and report.items[0].reimport.area <= 1e-9
    box = bd.Box(1, 2, 3).wrapped
    same, notes = prepare.exact_nurbs_conics(box, 1e-9)
    assert same is box and notes == []
    # the check can fail: nothing is within a negative distance
    with pytest.raises(KernelError, match="deviates"):
        prepare.exact_nurbs_conics(built.shape.wrapped, -1.0)


# --------------------------------------------------------------------------- the formulas' figures (issue 8)

def _closed_form(cube_edge=10.0, tolerance=1e-9):
    # a cube of edge 10: volume 1000, area 600
    return export.Expected(cube_edge ** 3, 6 * cube_edge ** 2, tolerance, "closed form")


def test_expected_figures_are_recorded_beside_file_and_shape(tmp_path, cube):
    report = export.export_step([("c", cube)], tmp_path / "c.step", expected=[_closed_form()])
    f = report.items[0].formula
    assert f.source == "closed form" and f.volume == 1000.0 and f.area == 600.0
    assert f.file_volume <= 1e-12 and f.file_area <= 1e-12
    assert f.memory_volume <= 1e-12 and f.memory_area <= 1e-12
    assert report.to_dict()["items"][0]["formula"]["file_volume"] == f.file_volume


def test_a_shape_off_its_formulas_is_refused_before_anything_is_written(tmp_path, cube):
    with pytest.raises(CheckFailed, match=r"STEP not written: item 'c': the in-memory shape's volume 1000 differs "
                                          r"from the volume by the closed form 1001 by 0\.000999"):
        export.export_step([("c", cube)], tmp_path / "out" / "c.step",
                           expected=[export.Expected(1001.0, 600.0, 1e-9, "closed form")])
    assert files(tmp_path) == []   # not even the folder


def test_a_file_off_the_shape_says_which_agrees_with_the_formula(tmp_path, cube, monkeypatch):
    real = step._reread_step

    def shrunk(tmp):  # the file "comes back" 1 % smaller in volume
        back = real(tmp)
        p = back[0].props
        return [back[0].__class__(**{**back[0].__dict__, "props": p.__class__(p.volume * 0.99, p.area, p.centroid)})]
    monkeypatch.setattr(step, "_reread_step", shrunk)
    with pytest.raises(CheckFailed) as caught:
        export.export_step([("c", cube)], tmp_path / "c.step", expected=[_closed_form()])
    message = str(caught.value)
    assert re.search(r"re-imported volume differs by 0\.01 \(relative\) from the in-memory shape's "
                     r"\(file 990, in memory 1000\), tolerance 1e-06; volume by the closed form 1000: "
                     r"the file's is 0\.01 from it, the in-memory shape's 0;", message), message
    assert "the file's volume 990 differs from the volume by the closed form 1000 by 0.01" in message
    assert files(tmp_path) == []


def test_expected_argument_is_checked(tmp_path, cube):
    with pytest.raises(ValueError, match=r"expected: expected 1 entries \(one per item\), got 2"):
        export.export_step([("c", cube)], tmp_path / "c.step", expected=[None, None])
    with pytest.raises(ValueError, match=r"expected\[0\]: expected a parasurf.io.step.Expected or None"):
        export.export_step([("c", cube)], tmp_path / "c.step", expected=[(1000.0, 600.0)])
    with pytest.raises(ValueError, match=r"expected: expected a sequence"):
        export.export_step([("c", cube)], tmp_path / "c.step", expected=_closed_form())
    with pytest.raises(ValueError, match=r"expected\[0\].tolerance"):
        export.export_step([("c", cube)], tmp_path / "c.step", expected=[_closed_form(tolerance=-1.0)])
    assert files(tmp_path) == []


def test_topology_read_back_in_other_numbers_is_named():
    """Solids, faces and distinct edges read back are counted against the shapes written."""
    from types import SimpleNamespace

    box = bd.Solid.make_box(1, 2, 3).wrapped             # 1 solid, 6 faces, 12 edges
    cylinder = bd.Solid.make_cylinder(1, 2).wrapped      # 1 solid, 3 faces, 3 edges (seam included)
    item = SimpleNamespace(name="bracket")
    assert step._topology_problems([item], (box,), [SimpleNamespace(shape=box)]) == []
    [problem] = step._topology_problems([item], (box,), [SimpleNamespace(shape=cylinder)])
    assert problem == ("item 'bracket': read back {'solid': 1, 'face': 3, 'edge': 3}, "
                       "wrote {'solid': 1, 'face': 6, 'edge': 12}")


def test_written_file_reads_back_with_the_counts_written(tmp_path):
    """End to end: a written box and cylinder pass the count check (it runs on every verified write)."""
    target = tmp_path / "two.step"
    report = export.export_step([("box", bd.Solid.make_box(1, 2, 3)), ("pin", bd.Solid.make_cylinder(1, 2))],
                                target)
    back = exchange.read_step(str(target))
    faces = [parasurf.kernel.topo.count(b.shape, "face", unique=True) for b in back]
    # the box's 6; the cylinder's 2 caps and its closed side divided in two for other readers (split_closed)
    assert report.split_closed and faces == [it.n_faces for it in report.items] == [6, 4]
