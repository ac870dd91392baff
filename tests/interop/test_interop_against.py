"""Bring your own B-rep: build123d, CadQuery and STEP files checked against the formulas, edited parts by coverage.

The shapes are made here with the libraries' own calls and written with their own STEP writers.
Every distance parasurf reports is measured again by ``BRepExtrema_DistShapeShape`` from the same
sample points, in a loop of this file's own (not parasurf's kernel module); every expected
coverage is counted from where the boolean's box lies, never read off the code under test.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import build123d as bd
import cadquery as cq
import cadquery.func
import numpy as np
import pytest

import parasurf as ps
from _shapes import brepextrema  # OpenCascade's own distance, shared with tests/test_distance.py
from parasurf.app import cli, parallel
from parasurf.check import cross_check
from parasurf.interop.foreign import ForeignShape, foreign_shape, step_products

CONSOLE = Path(sys.executable).with_name("parasurf")

#: Ex. 6-1: the line [1 1 0]-[6 2 0] about the x axis (a cone frustum's lateral face)
CONE = ps.Revolution(ps.Line([1, 1, 0], [6, 2, 0]))
#: the box the edits cut away or add: x in [3, 4], y in [-3, 3], z in [1, 3]
BOX_CENTRE, BOX_SIZE = (3.5, 0.0, 2.0), (1.0, 6.0, 2.0)
#: a hyperbolic paraboloid ruled between two skew lines (Eq. 6-43)
C0, C1 = ([0, 0, 0], [4, 0, 0]), ([0, 3, 2], [4, 3, -1])
RULED = ps.Ruled(ps.Line(*C0), ps.Line(*C1))
GRID = (24, 24)


def sample_points(surface, us, vs) -> np.ndarray:
    return surface.grid(np.asarray(us, float), np.asarray(vs, float)).reshape(-1, 3)


def in_box(points: np.ndarray) -> np.ndarray:
    lo = np.array(BOX_CENTRE) - 0.5 * np.array(BOX_SIZE)
    hi = np.array(BOX_CENTRE) + 0.5 * np.array(BOX_SIZE)
    return np.all((points > lo) & (points < hi), axis=-1)


@pytest.fixture(scope="module")
def solids():
    """The cone region revolved by build123d, and the same with the box cut away and with it added."""
    face = bd.Face(bd.Wire(bd.Polyline((1, 0, 0), (1, 1, 0), (6, 2, 0), (6, 0, 0), close=True)))
    solid = bd.revolve(face, bd.Axis((0, 0, 0), (1, 0, 0)), 360)
    box = bd.Pos(*BOX_CENTRE) * bd.Box(*BOX_SIZE)
    return {"solid": solid, "cut": solid - box, "union": solid + box}


@pytest.fixture(scope="module")
def steps(solids, tmp_path_factory):
    folder = tmp_path_factory.mktemp("steps")
    out = {}
    for name, shape in solids.items():
        out[name] = folder / f"{name}.step"
        bd.export_step(shape, str(out[name]))
    return out


@pytest.fixture(scope="module")
def ex66_sweep(tmp_path_factory):
    """Ex. 6-6's square swept by build123d (corrected Frenet) along a spline of the path, as a STEP file."""
    from parasurf.interop import operations

    surface = __import__("parasurf.examples.ex6_06_square_sweep", fromlist=["PARTS"]).PARTS[0].surface
    op = next(op for op in operations(surface, libraries=("build123d",)) if not op.options["is_frenet"])
    path = tmp_path_factory.mktemp("sweep") / "ex66.step"
    bd.export_step(op.shape, str(path))
    return surface, path


def agrees(report, surface, shape, covered_only=False):
    """The report's distances against BRepExtrema from the same samples; returns the independent distances."""
    theirs = brepextrema(shape, sample_points(surface, report.us, report.vs))
    ours = report.distances.ravel()
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-9 * report.size)
    return theirs


# ---------------------------------------------------------------------------
# what holds a user's B-rep
# ---------------------------------------------------------------------------
def test_every_holder_gives_the_same_shape(solids, steps):
    solid = solids["solid"]
    workplane = cq.Workplane("XY").add(cq.Shape.cast(solid.wrapped))
    holders = [solid, solid.wrapped, cq.Shape.cast(solid.wrapped), workplane, str(steps["solid"]), steps["solid"]]
    found = [foreign_shape(h) for h in holders]
    assert [f.source for f in found] == ["build123d", "OCP", "CadQuery", "CadQuery", "STEP file", "STEP file"]
    assert {len(bd.Shape.cast(f.shape).faces()) for f in found} == {3}
    assert found[-1].path == str(steps["solid"].resolve()) and found[-1].props.volume > 0
    with pytest.raises(ValueError, match="shape: expected a STEP file path or a build123d"):
        foreign_shape(42)
    with pytest.raises(ValueError, match="no STEP file at"):
        foreign_shape("/nonexistent/part.step")
    with pytest.raises(ValueError, match="expected a STEP file"):
        foreign_shape("part.iges")


def test_a_file_of_several_products_is_read_by_name(tmp_path):
    path = tmp_path / "two.step"
    ps.export_step([("ring", ps.to_brep(ps.Cylinder(1.0, 2.0))), ("ball", ps.to_brep(ps.Sphere(1.5)))], path)
    assert step_products(path) == ["ring", "ball"]
    ball = foreign_shape(path, "ball")
    assert ball.product == "ball" and ball.products == ("ring", "ball") and "product 'ball'" in ball.describe()
    assert cross_check(ps.Sphere(1.5), ball, samples=(8, 8)).passed
    with pytest.raises(ValueError, match=r"holds 2 products \['ring', 'ball'\]: name the one"):
        foreign_shape(path)
    with pytest.raises(ValueError, match="no product named 'cube'"):
        foreign_shape(path, "cube")


# ---------------------------------------------------------------------------
# unedited: the distances are BRepExtrema's from the same samples
# ---------------------------------------------------------------------------
def test_a_build123d_revolve_from_step_is_the_formula(steps):
    report = cross_check(CONE, str(steps["solid"]), samples=GRID)
    assert report.passed, report.reasons
    assert report.coverage.fraction == 1.0 and report.coverage.complete and not report.coverage.judged
    theirs = agrees(report, CONE, foreign_shape(steps["solid"]).shape)
    assert report.max_distance == pytest.approx(theirs.max(), abs=1e-12 * report.size)
    assert "STEP file solid.step" in report.kind


def test_a_cadquery_ruled_loft_is_the_formula():
    wires = [cq.Wire.assembleEdges([cq.Edge.makeLine(cq.Vector(*a), cq.Vector(*b))]) for a, b in (C0, C1)]
    loft = cadquery.func.loft(wires, ruled=True)
    report = cross_check(RULED, loft, samples=GRID)
    assert report.passed, report.reasons
    agrees(report, RULED, loft.wrapped)


def test_a_cadquery_workplane_loft_between_squares_is_the_formula():
    # a pyramid frustum: the square of side 4 at z = 0 ruled to the square of side 2 at z = 3
    big, small = ([(-2, -2), (2, -2), (2, 2), (-2, 2)], 0.0), ([(-1, -1), (1, -1), (1, 1), (-1, 1)], 3.0)
    frustum = (cq.Workplane("XY").polyline(big[0]).close().workplane(offset=small[1]).polyline(small[0]).close()
               .loft(ruled=True))
    ruled = ps.Ruled(*(ps.Polyline([[x, y, z] for x, y in corners], closed=True) for corners, z in (big, small)))
    report = cross_check(ruled, frustum, samples=GRID)
    assert report.passed, report.reasons
    agrees(report, ruled, frustum.val().wrapped)


def test_a_build123d_sweep_from_step_is_measured_as_brepextrema_measures_it(ex66_sweep):
    surface, path = ex66_sweep
    report = cross_check(surface, path, samples=GRID)
    # the spline path leaves the sweep ~1e-5 off the formula: over the exact bound, said so
    assert not report.passed and any(r.startswith("max_distance") for r in report.reasons)
    theirs = agrees(report, surface, foreign_shape(path).shape)
    assert 1e-6 < report.max_distance == pytest.approx(theirs.max(), rel=1e-6)
    assert report.coverage.fraction < 1.0   # the exact bound is held; only the first section is that close


# ---------------------------------------------------------------------------
# edited: coverage
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("edit", ["cut", "union"])
def test_an_edited_revolve_is_covered_where_its_faces_survive(steps, edit):
    report = cross_check(CONE, steps[edit], samples=GRID)
    cover = report.coverage
    points = sample_points(CONE, report.us, report.vs)
    removed = in_box(points)
    assert 0 < removed.sum() < removed.size
    assert cover.covered == removed.size - removed.sum() and cover.fraction < 1.0
    np.testing.assert_array_equal(cover.mask.ravel(), ~removed)
    theirs = agrees(report, CONE, foreign_shape(steps[edit]).shape)
    assert np.all(theirs[~removed] <= cover.bound) and np.all(theirs[removed] > cover.bound)
    # unedited by default: the whole part is held to the formula and fails where it was edited
    assert not report.passed and any(r.startswith("max_distance") for r in report.reasons)
    assert report.max_distance == pytest.approx(theirs.max(), abs=1e-12 * report.size)


def test_an_edited_part_is_accepted_with_min_coverage(steps):
    report = cross_check(CONE, steps["cut"], samples=GRID, min_coverage=0.9)
    cover = report.coverage
    assert cover.judged and 0.9 <= cover.fraction < 1.0
    assert report.passed, report.reasons
    # the deviation judged is that of the covered samples; the farthest sample is still reported
    assert report.max_distance == cover.max_distance <= cover.bound < cover.farthest
    assert any("area and volume not judged" in n for n in report.notes)
    stricter = cross_check(CONE, steps["cut"], samples=GRID, min_coverage=0.99)
    assert not stricter.passed and stricter.reasons[0].startswith("coverage ")


def test_a_shape_can_carry_its_min_coverage(solids):
    shape = ForeignShape(solids["cut"].wrapped, "build123d", min_coverage=0.9)
    assert cross_check(CONE, shape, samples=(12, 12)).passed
    assert not cross_check(CONE, shape, samples=(12, 12), min_coverage=1.0).passed


def test_faces_restrict_the_check(solids):
    solid = solids["solid"]
    lateral = [i for i, f in enumerate(solid.faces()) if f.geom_type == bd.GeomType.CONE]
    report = cross_check(CONE, solid, samples=(12, 12), faces=lateral)
    assert report.passed and report.coverage.faces == lateral
    planes = cross_check(CONE, solid, samples=(12, 12), faces=lambda f: f.geom_type == bd.GeomType.PLANE)
    assert not planes.passed and planes.coverage.fraction < 0.5
    with pytest.raises(ValueError, match="faces: the shape has 3 faces"):
        cross_check(CONE, solid, samples=(8, 8), faces=[3])
    with pytest.raises(ValueError, match="no face of the shape's 3 was selected"):
        cross_check(CONE, solid, samples=(8, 8), faces=[])
    for bad in (0.0, 1.5, "half"):
        with pytest.raises(ValueError, match="min_coverage"):
            cross_check(CONE, solid, samples=(8, 8), min_coverage=bad)


def test_the_report_carries_the_coverage(steps):
    report = cross_check(CONE, steps["cut"], samples=(8, 8))
    plain = json.loads(json.dumps(report.to_dict(), allow_nan=False))
    assert plain["coverage"]["fraction"] == report.coverage.fraction and "mask" not in plain["coverage"]
    full = report.to_dict(per_sample=True)
    assert np.asarray(full["coverage"]["mask"]).shape == (8, 8)


# ---------------------------------------------------------------------------
# the command line and the part script
# ---------------------------------------------------------------------------
def cone_script(folder: Path, names=("cone",), against=None, min_coverage=None) -> Path:
    path = folder / "cones.py"
    extra = "" if against is None else f", against={str(against)!r}"
    extra += "" if min_coverage is None else f", min_coverage={min_coverage!r}"
    parts = ", ".join(f"ps.Part({n!r}, CONE, description='Ex. 6-1', equations=('6-1',), samples={GRID!r}{extra})"
                      for n in names)
    path.write_text("import parasurf as ps\nCONE = ps.Revolution(ps.Line([1, 1, 0], [6, 2, 0]))\n"
                    f"PARTS = [{parts}]\n")
    return path


def run_cli(capsys, *argv):
    code = cli.main([*argv, "--json"])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if out else None), err


@pytest.fixture
def in_process(monkeypatch):
    monkeypatch.setattr(parallel, "default_jobs", lambda: 1)


def test_check_against_a_step_file(tmp_path, steps, capsys, in_process):
    code, report, _ = run_cli(capsys, "check", str(cone_script(tmp_path)), "--against", str(steps["solid"]))
    assert code == 0
    p = report["parts"][0]
    assert p["status"] == "passed" and "solid.step" in p["kind"] and p["coverage"] == 1.0
    assert p["against"]["source"] == "STEP file" and p["against"]["independent"]["disagree"] == 0
    a = p["against"]
    theirs = brepextrema(foreign_shape(steps["solid"]).shape, sample_points(CONE, a["us"], a["vs"]))
    assert p["max_distance"] == pytest.approx(theirs.max(), abs=1e-12 * p["size"])
    # the frustum x in [1, 6], radii 1 and 2: pi h (r0^2 + r0 r1 + r1^2) / 3
    assert p["measures"]["volume"] == pytest.approx(np.pi * 5 * (1 + 2 + 4) / 3, rel=1e-9)
    assert p["operations"] is None     # check runs no operations unless asked


def test_check_against_an_edited_part(tmp_path, steps, capsys, in_process):
    script = cone_script(tmp_path)
    code, report, _ = run_cli(capsys, "check", str(script), "--against", str(steps["cut"]))
    p = report["parts"][0]
    assert code == 1 and p["status"] == "failed" and p["coverage"] < 1.0
    covered = np.asarray(p["coverage_map"], bool)
    assert covered.shape == GRID and covered.sum() == p["covered"]
    a = p["against"]
    points = sample_points(CONE, a["us"], a["vs"])
    np.testing.assert_array_equal(covered.ravel(), ~in_box(points))
    theirs = brepextrema(foreign_shape(steps["cut"]).shape, points)
    assert np.max(theirs[covered.ravel()]) <= p["distance_bound"]
    assert p["covered_max_distance"] <= p["distance_bound"]
    code, report, _ = run_cli(capsys, "check", str(script), "--against", str(steps["cut"]), "--min-coverage", "0.9")
    p = report["parts"][0]
    assert code == 0 and p["status"] == "passed" and p["max_distance"] <= p["distance_bound"]


def test_several_files_go_to_their_parts_by_name(tmp_path, steps, capsys, in_process):
    files = []
    for name in ("whole", "edited"):
        files.append(tmp_path / f"{name}.step")
        files[-1].write_bytes(steps["solid" if name == "whole" else "cut"].read_bytes())
    script = cone_script(tmp_path, names=("whole", "edited", "own"))
    code, report, _ = run_cli(capsys, "check", str(script), "--against", *map(str, files))
    by_name = {p["name"]: p for p in report["parts"]}
    assert by_name["whole"]["status"] == "passed" and "whole.step" in by_name["whole"]["kind"]
    assert by_name["edited"]["status"] == "failed" and by_name["edited"]["coverage"] < 1.0
    assert by_name["own"]["against"] is None and not by_name["own"]["kind"].startswith("foreign")
    assert code == 1


def test_against_usage_errors_are_one_line(tmp_path, steps, capsys, in_process):
    script = cone_script(tmp_path, names=("a", "b"))
    cases = [(["--against", str(tmp_path / "missing.step")], "no STEP file at"),
             (["--against", str(steps["solid"])], "no part is named like the products"),
             (["--min-coverage", "0.5"], "only with --against"),
             (["--against", str(steps["solid"]), "--min-coverage", "2"], "--min-coverage")]
    for extra, needle in cases:
        code, report, err = run_cli(capsys, "check", str(script), *extra)
        assert code == 2 and report is None and needle in err and len(err.strip().splitlines()) == 1, err


def test_part_against_field(tmp_path, steps, solids):
    from parasurf.app.pipeline import process_part

    part = ps.Part("cone", CONE, description="x", equations=("6-1",), samples=(12, 12), against=solids["cut"],
                   min_coverage=0.9)
    record = process_part(part)
    assert record.status.value == "passed" and record.kind.startswith("foreign (build123d")
    assert record.against.min_coverage == 0.9 and record.against.judged
    with pytest.raises(ValueError, match="against: expected a STEP file"):
        ps.Part("cone", CONE, against=tmp_path / "cone.iges")
    with pytest.raises(ValueError, match="against: expected a STEP file path or a build123d"):
        ps.Part("cone", CONE, against=3)
    with pytest.raises(ValueError, match="min_coverage: only with against="):
        ps.Part("cone", CONE, min_coverage=0.5)


def test_console_script_check_against_json(tmp_path, steps):
    script = cone_script(tmp_path)
    done = subprocess.run([str(CONSOLE), "check", str(script), "--against", str(steps["cut"]), "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, done.stderr
    p = json.loads(done.stdout)["parts"][0]
    assert 0 < p["coverage"] < 1 and "Traceback" not in done.stderr


def test_the_example_checks_a_foreign_step_file():
    from parasurf.app.pipeline import process_part

    parts = __import__("parasurf.examples.check_foreign_step", fromlist=["PARTS"]).PARTS
    assert parts and all(p.against is not None for p in parts)
    for part in parts:
        record = process_part(part, samples=(16, 16))
        assert record.status.value == "passed", record.reason
        assert record.against is not None and record.against.source == "STEP file"
