"""The report's comparisons: library operations, frame diagnosis, accurate measures, coverage; JSON and page.

Expected values are closed forms (pi R^2 L, the mug's disc integral) or the kernel's own default
call made here (``BRepGProp`` with no tolerance, what build123d ``.volume`` and CadQuery
``Volume()`` return), never figures read off the code under test.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from OCP.BRepGProp import BRepGProp
from OCP.GProp import GProp_GProps

import parasurf as ps
from parasurf.app import against, cli, parallel, report_html, report_json
from parasurf.app.pipeline import process_part
from parasurf.kernel import topo

R, L = 1.5, 4.0
#: the mug of Fig. 6-10, by the disc integral of its profile (tests/analytic/test_mug.py)
MUG_VOLUME = 6.41435268753667


@pytest.fixture(autouse=True)
def small_operations(monkeypatch):
    # the operations' own cross-checks on a coarse grid: the plumbing is under test here
    monkeypatch.setattr(against, "OPERATION_SAMPLES", (9, 9))
    monkeypatch.setattr(parallel, "default_jobs", lambda: 1)


def solid_cylinder(name="cylinder") -> ps.Part:
    """[0 0 0] -> [0 R 0] -> [L R 0] -> [L 0 0] about x: a solid cylinder (both ends on the axis)."""
    return ps.Part(name, ps.Revolution(ps.Polyline([[0, 0, 0], [0, R, 0], [L, R, 0], [L, 0, 0]])),
                   description="solid cylinder", equations=("6-1",), samples=(12, 12))


def part_entry(record) -> dict:
    return report_json.build_report([record.to_dict()])["parts"][0]


def test_operations_are_in_the_record_and_the_json():
    record = process_part(solid_cylinder(), operations=True)
    assert record.status.value == "passed"
    ops = record.operations
    assert [op["library"] for op in ops] == ["build123d", "cadquery"]
    for op in ops:
        assert op["construction"] == "revolve" and op["call"] and op["passed"] and op["valid"]
        assert op["max_distance"] < 1e-12 and op["volume_brep"] == pytest.approx(math.pi * R * R * L, rel=1e-12)
        assert "frames" not in op and op["seconds"] > 0
    assert record.frame_diagnosis == [] and record.timings["operations"] > 0
    entry = part_entry(record)
    json.loads(report_json.to_json({"parts": [entry]}))
    assert entry["operations"] == ops


def test_operations_are_off_unless_asked():
    assert process_part(solid_cylinder()).operations is None


def test_measures_say_when_the_kernel_default_is_off():
    mug = ps.Part("mug", ps.mug(), description="Fig. 6-10", equations=("6-7",), samples=(16, 16))
    record = process_part(mug)
    m = record.measures
    assert m["volume"] == pytest.approx(MUG_VOLUME, rel=1e-9) and m["volume_error"] < 1e-9
    # what build123d .volume and CadQuery Volume() call: BRepGProp with its defaults
    default = GProp_GProps()
    BRepGProp.VolumeProperties_s(topo.to_topods(ps.to_brep(ps.mug())), default)
    assert m["default_volume"] == pytest.approx(default.Mass(), rel=1e-12)
    assert m["default_off"] and abs(default.Mass() - MUG_VOLUME) / MUG_VOLUME > 0.1
    assert f"Volume() gives {default.Mass():.10g}, accurate {MUG_VOLUME:.10g}" in m["note"]
    assert m["scope"] == "solid"      # the check's own entries are still there
    page = report_html.render_html(report_json.build_report([record.to_dict()]))
    assert "kernel default off:" in page and f"{default.Mass():.10g}" in page


def test_a_cylinder_needs_no_note():
    record = process_part(solid_cylinder())
    m = record.measures
    assert m["volume"] == pytest.approx(math.pi * R * R * L, rel=1e-12)
    assert not m["default_off"] and m["note"] is None


@pytest.fixture(scope="module")
def helix_sweep(tmp_path_factory):
    """Ex. 6-4's helicoid with its operations, written out with pictures (coarse grids)."""
    folder = tmp_path_factory.mktemp("helix")
    part = __import__("parasurf.examples.ex6_04_helical_sweep", fromlist=["PARTS"]).PARTS[0]
    saved = against.OPERATION_SAMPLES
    against.OPERATION_SAMPLES = (9, 9)
    try:
        record = process_part(part, folder, formats=(), samples=(12, 12), operations=True)
    finally:
        against.OPERATION_SAMPLES = saved
    return record, folder


def test_a_sweep_has_its_frame_diagnosis(helix_sweep):
    record, _ = helix_sweep
    sweeps = [op for op in record.operations if op["construction"] == "sweep"]
    assert sweeps and len(record.frame_diagnosis) == len(sweeps)
    for op, frames in zip(sweeps, record.frame_diagnosis):
        assert (frames["library"], frames["options"]) == (op["library"], op["options"])
        n = len(frames["s"])
        assert n > 10 and all(len(frames[k]) == n for k in ("formula", "tangent", "frenet", "rmf", "torsion"))
    assert {frames["options"]["is_frenet"] for frames in record.frame_diagnosis} == {False, True}
    json.loads(report_json.to_json({"parts": [part_entry(record)]}))


def test_the_page_compares_parasurf_with_each_operation(helix_sweep):
    record, folder = helix_sweep
    assert Path(record.pictures["frames"]).is_file()
    report = report_json.build_report([record.to_dict()], outdir=folder)
    page = report_html.render_html(report, pictures_root=folder)
    assert "parasurf beside the libraries" in page and page.count("<b>parasurf</b>") == 1
    for op in record.operations:
        assert f"<code>{op['call'][:40]}" in page.replace("&quot;", '"').replace("&#x27;", "'")
    assert 'alt="ex6_04_helical_sweep frames"' in page and "data:image/png;base64," in page


def test_the_page_shows_an_edited_part_s_coverage(tmp_path):
    parts = __import__("parasurf.examples.check_foreign_step", fromlist=["PARTS"]).PARTS
    record = process_part(parts[0], tmp_path, formats=(), samples=(16, 16))
    assert record.status.value == "passed" and 0.75 <= record.coverage < 1
    assert Path(record.pictures["coverage"]).is_file()
    page = report_html.render_html(report_json.build_report([record.to_dict()], outdir=tmp_path),
                                   pictures_root=tmp_path)
    assert "<h3>Coverage</h3>" in page and "judged on the covered samples" in page
    assert 'alt="foreign_cone_edited coverage"' in page


def test_the_command_line_switches_operations(tmp_path, capsys):
    script = tmp_path / "cyl.py"
    script.write_text("import parasurf as ps\n"
                      "PARTS = [ps.Part('cyl', ps.Revolution(ps.Polyline([[0, 0, 0], [0, 1.5, 0], [4, 1.5, 0], "
                      "[4, 0, 0]])), description='solid cylinder', equations=('6-1',), samples=(8, 8))]\n")
    runs = {("check",): None, ("check", "--operations"): 2, ("build", "--no-pictures"): None,
            ("build", "--operations", "--no-pictures"): 2, ("build", "--no-operations", "--no-pictures"): None}
    for argv, expected in runs.items():
        extra = ["-o", str(tmp_path / "out"), "--format", "step"] if argv[0] == "build" else []
        code = cli.main([argv[0], str(script), *argv[1:], *extra, "--json"])
        out, _ = capsys.readouterr()
        ops = json.loads(out)["parts"][0]["operations"]
        assert code == 0 and (ops if ops is None else len(ops)) == expected, argv
