"""parasurf.pipeline: loading part scripts, one part through the stages, many parts with a report.

The kernel stages (build, check, export) are replaced here by small stand-ins that return a
real build123d sphere and a hand-made check report, so these tests pin the pipeline's own
logic (status, reasons, files, book values, errors) independently of the kernel layers; the
real kernel is exercised end to end by tests/test_gallery.py.
"""
from __future__ import annotations

import io
import json
import math
import re
import textwrap
import types

import numpy as np
import pytest

import parasurf as ps
from parasurf.app import pictures as _pictures
from parasurf.app import pipeline
from parasurf.app.pipeline import UserError
from parasurf.app.record import PartRecord, Status, decide
from parasurf.check import CheckReport
from parasurf.errors import KernelError

R = 2.0


def _check_report(passed=True, reasons=(), distance=1e-12, samples=(64, 64)):
    # Closed forms of the sphere of radius R: area 4 pi R^2, volume 4/3 pi R^3; the distance
    # bound is 1e-9 of the size 2 R.
    return CheckReport(
        samples=tuple(samples), n_points=samples[0] * samples[1], size=2 * R, tolerance=1e-9 * 2 * R, exact=True,
        max_distance=distance, rms_distance=distance / 3, max_normal_angle=1e-10, max_curvature_error=1e-9,
        area_analytic=4 * math.pi * R**2, area_brep=4 * math.pi * R**2, area_error=0.0,
        volume_analytic=4 / 3 * math.pi * R**3, volume_brep=4 / 3 * math.pi * R**3, volume_error=0.0,
        valid=True, passed=passed, reasons=list(reasons))


@pytest.fixture
def fake_kernel(monkeypatch):
    """Stand-in kernel stages; a part's ``build_options`` steer them (fake_fail, fake_raise...)."""
    import build123d as bd

    calls = []

    def build(part):
        calls.append(("build", part.name))
        if part.build_options.get("fake_raise"):
            raise KernelError("BRepBuilderAPI_MakeFace", "face not done")
        radius = part.build_options.get("fake_radius", R)
        return types.SimpleNamespace(shape=bd.Solid.make_sphere(radius), exact=True, tolerance=1e-7,
                                     kind="sphere", notes=("stand-in",))

    def check(part, built, samples):
        calls.append(("check", part.name, samples))
        if part.build_options.get("fake_fail"):
            return _check_report(False, ["max distance 0.1 > bound 1e-9"], distance=0.1, samples=samples)
        return _check_report(samples=samples)

    def export(fmt, part, built, path, unit):
        calls.append(("export", part.name, fmt, unit))
        if part.build_options.get("fake_export_raise"):
            raise KernelError("STEPControl_Writer", "write failed")
        path.write_text(f"{fmt} of {part.name} in {unit}\n")

    monkeypatch.setattr(pipeline, "_build", build)
    monkeypatch.setattr(pipeline, "_check", check)
    monkeypatch.setattr(pipeline, "_export", export)
    return calls


def _sphere_part(name="ball", **kw):
    return ps.Part(name=name, surface=ps.Sphere(R), description="sphere", equations=("6-2",), **kw)


def _write(path, text):
    path.write_text(textwrap.dedent(text))
    return path


SCRIPT = """\
import parasurf as ps
PARTS = [ps.Part(name={name!r}, surface=ps.Sphere(2.0), description="a ball", equations=("6-2",),
                 build_options={opts!r}, flag={flag!r})]
"""


def script(tmp_path, name="ball", opts=None, flag=None, file=None):
    return _write(tmp_path / (file or f"{name}.py"), SCRIPT.format(name=name, opts=opts or {}, flag=flag))


# ---------------------------------------------------------------------------
# load_parts
# ---------------------------------------------------------------------------
def test_load_parts_reads_PARTS(tmp_path):
    parts = pipeline.load_parts(script(tmp_path))
    assert [p.name for p in parts] == ["ball"]
    assert isinstance(parts[0].surface, ps.Sphere)


def test_load_parts_calls_parts_function_and_not_main_block(tmp_path):
    p = _write(tmp_path / "f.py", """\
        import parasurf as ps
        def parts():
            return [ps.Part(name="a", surface=ps.Sphere(1.0)), ps.Part(name="b", surface=ps.Sphere(2.0))]
        if __name__ == "__main__":
            raise SystemExit("a part script's main block must not run")
        """)
    assert [p.name for p in pipeline.load_parts(p)] == ["a", "b"]


def test_load_parts_script_can_import_its_neighbour(tmp_path):
    _write(tmp_path / "_helper_radius.py", "RADIUS = 3.0\n")
    p = _write(tmp_path / "uses.py", """\
        import parasurf as ps
        from _helper_radius import RADIUS
        PARTS = [ps.Part(name="n", surface=ps.Sphere(RADIUS))]
        """)
    assert pipeline.load_parts(p)[0].surface.r == 3.0


def test_missing_file(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        pipeline.load_parts(tmp_path / "nope.py")


def test_folder_is_not_a_script(tmp_path):
    with pytest.raises(UserError, match="not a file"):
        pipeline.load_parts(tmp_path)


def test_script_that_raises_reports_file_line_in_one_line(tmp_path):
    p = _write(tmp_path / "bad.py", "import math\nx = 1\ny = x / 0\n")
    with pytest.raises(UserError) as err:
        pipeline.load_parts(p)
    msg = str(err.value)
    assert msg == f"{p.resolve()}:3: ZeroDivisionError: division by zero"
    assert "\n" not in msg


def test_script_with_bad_part_reports_the_scripts_line(tmp_path):
    # The ValueError is raised inside parasurf; the line reported is the script's call.
    p = _write(tmp_path / "neg.py", "import parasurf as ps\n\nPARTS = [ps.Part(name='x', surface=ps.Sphere(-1.0))]\n")
    with pytest.raises(UserError) as err:
        pipeline.load_parts(p)
    msg = str(err.value)
    assert msg.startswith(f"{p.resolve()}:3: ValueError: ")
    assert "\n" not in msg


def test_syntax_error_reports_line(tmp_path):
    p = _write(tmp_path / "syn.py", "x = 1\ndef (:\n")
    with pytest.raises(UserError, match=r"syn\.py:2: SyntaxError"):
        pipeline.load_parts(p)


def test_syntax_error_in_an_imported_helper(tmp_path):
    _write(tmp_path / "_broken_helper.py", "x = (\n")
    p = _write(tmp_path / "uses_broken.py", "import parasurf\nimport _broken_helper\n")
    with pytest.raises(UserError) as err:
        pipeline.load_parts(p)
    msg = str(err.value)
    assert msg.startswith(f"{p.resolve()}:2: SyntaxError: ")
    assert "_broken_helper.py:1)" in msg and "\n" not in msg


def test_script_calling_exit(tmp_path):
    p = _write(tmp_path / "ex.py", "import sys\nsys.exit(3)\n")
    with pytest.raises(UserError, match=r"sys\.exit\(3\)"):
        pipeline.load_parts(p)


def test_script_without_parts(tmp_path):
    p = _write(tmp_path / "none.py", "x = 1\n")
    with pytest.raises(UserError, match="neither a PARTS list nor a parts"):
        pipeline.load_parts(p)


@pytest.mark.parametrize("body, match", [
    ("PARTS = 3", r"PARTS: expected a list of parasurf.Part, got int"),
    ("PARTS = [ps.Part(name='a', surface=ps.Sphere(1.0)), 'b']", r"PARTS\[1\]: expected a parasurf.Part, got str"),
    ("PARTS = []", "PARTS is empty"),
    ("PARTS = [ps.Part(name='a', surface=ps.Sphere(1.0))] * 2", "'a' is used twice"),
    ("def parts():\n    return {}", r"parts\(\): expected a list of parasurf.Part, got dict"),
    ("def parts():\n    raise RuntimeError('boom')", r"w\.py:3: parts\(\) raised RuntimeError: boom"),
])
def test_wrong_types(tmp_path, body, match):
    p = _write(tmp_path / "w.py", "import parasurf as ps\n" + body + "\n")
    with pytest.raises(UserError, match=match):
        pipeline.load_parts(p)


# ---------------------------------------------------------------------------
# book values
# ---------------------------------------------------------------------------
def test_value_tolerance_rule():
    # Three or more decimals: rounded, half a unit of the last digit; otherwise 1e-9 relative.
    assert pipeline._value_tolerance(0.433) == pytest.approx(5e-4)
    assert pipeline._value_tolerance(1.7862) == pytest.approx(5e-5)
    assert pipeline._value_tolerance(2.0) == pytest.approx(2e-9)
    assert pipeline._value_tolerance(0.25) == pytest.approx(1e-9)
    assert pipeline._value_tolerance(math.sqrt(3) / 4) == pytest.approx(1e-9)


def test_book_values_beside_computed():
    # Q(t, phi) = [r cos t, r sin t cos phi, r sin t sin phi] (Eq. 6-2) at t = pi/3, phi = 0:
    # [1, sqrt 3, 0] for r = 2. The "printed" 1.72 stands in for a transcription error.
    part = _sphere_part(book=(
        ps.BookValue("Q(pi/3, 0)", (math.pi / 3, 0.0), (1.0, 1.72, 0.0), (1.0, 1.732, 0.0), "printed 1.72"),
        ps.BookValue("Q(pi/2, pi/2)", (math.pi / 2, math.pi / 2), (0.0, 0.0, 2.0), (0.0, 0.0, 2.0)),
        ps.BookValue("wrong", (math.pi / 2, 0.0), (0.0, 2.0, 0.0), (0.0, 2.001, 0.0)),
    ))
    rows = pipeline.book_values(part)
    assert [r.label for r in rows] == ["Q(pi/3, 0)", "Q(pi/2, pi/2)", "wrong"]
    first = rows[0]
    assert first.book == [1.0, 1.72, 0.0] and first.expected == [1.0, 1.732, 0.0]
    assert first.computed == pytest.approx([1.0, math.sqrt(3), 0.0], abs=1e-15)
    assert first.erratum == "printed 1.72"
    assert first.error == pytest.approx(math.sqrt(3) - 1.732, abs=1e-15)
    assert first.agrees is True
    assert rows[1].agrees is True and rows[1].error < 1e-15
    assert rows[2].agrees is False and rows[2].error == pytest.approx(1e-3, abs=1e-12)


# ---------------------------------------------------------------------------
# process_part
# ---------------------------------------------------------------------------
def test_passed_part_writes_step_stl_and_pictures(tmp_path, fake_kernel):
    rec = pipeline.process_part(_sphere_part(), tmp_path, formats=("stl", "step"), unit="inch")
    assert rec.status == "passed" and rec.reason == "" and rec.unexpected_pass is False
    assert rec.passed is True and rec.valid is True
    assert rec.volume_brep == pytest.approx(4 / 3 * math.pi * 8)
    assert rec.step == str(tmp_path / "ball.step")
    assert (tmp_path / "ball.step").read_text() == "step of ball in inch\n"
    assert (tmp_path / "ball.stl").exists()
    assert [c[2] for c in fake_kernel if c[0] == "export"] == ["step", "stl"]  # canonical order
    assert set(rec.pictures) == {"surface", "deviation", "types"}
    for path in rec.pictures.values():
        assert _pictures.png_size(open(path, "rb").read()) == (320, 240)
    assert rec.picture_problems == []
    assert set(rec.timings) >= {"build", "check", "export", "pictures", "total"}
    json.dumps(rec.to_dict(), allow_nan=False)


def test_samples_are_capped(tmp_path, fake_kernel):
    pipeline.process_part(_sphere_part(samples=(64, 10)), None, samples=(20, 20))
    assert ("check", "ball", (20, 10)) in fake_kernel


def test_failing_check_is_failed_and_writes_no_files(tmp_path, fake_kernel):
    (tmp_path / "ball.step").write_text("an earlier run's file")
    rec = pipeline.process_part(_sphere_part(build_options={"fake_fail": True}), tmp_path)
    assert rec.status == "failed"
    assert rec.reason == "max distance 0.1 > bound 1e-9"
    assert rec.files == {} and rec.step is None
    assert not list(tmp_path.glob("*.step"))
    # The pictures are still drawn: they are how one sees what went wrong.
    assert set(rec.pictures) == {"surface", "deviation", "types"}


def test_flagged_part_that_fails_is_flagged_with_its_reason(tmp_path, fake_kernel):
    part = _sphere_part(build_options={"fake_fail": True}, flag="self-intersects (Ex. 6-3)")
    rec = pipeline.process_part(part, tmp_path)
    assert rec.status == "flagged"
    assert rec.reason == "self-intersects (Ex. 6-3)"
    assert rec.problems == ["max distance 0.1 > bound 1e-9"]


def test_flagged_part_that_passes_is_reported(tmp_path, fake_kernel):
    rec = pipeline.process_part(_sphere_part(flag="expected to self-intersect"), tmp_path)
    assert rec.status == "passed" and rec.unexpected_pass is True
    assert "expected to self-intersect" in rec.reason and "but passed" in rec.reason


def test_build_error_is_recorded_not_raised(tmp_path, fake_kernel):
    rec = pipeline.process_part(_sphere_part(build_options={"fake_raise": True}), tmp_path)
    assert rec.status == "failed"
    assert rec.reason == "build: KernelError: BRepBuilderAPI_MakeFace: face not done"
    assert ("check", "ball", (64, 64)) not in fake_kernel
    assert rec.files == {}
    # No B-rep: the deviation picture says so instead of failing the part.
    assert any("deviation" in p for p in rec.picture_problems)


def test_export_error_fails_the_part(tmp_path, fake_kernel, monkeypatch):
    rec = pipeline.process_part(_sphere_part(build_options={"fake_export_raise": True}), tmp_path, formats=("step",))
    assert rec.status == "failed"
    assert "export step: KernelError: STEPControl_Writer: write failed" in rec.reason
    assert rec.step is None


def test_export_error_removes_the_parts_other_files(tmp_path, fake_kernel, monkeypatch):
    # STEP is written first; the STL then fails: the part failed, so its STEP goes too.
    real = pipeline._export

    def export(fmt, part, built, path, unit):
        if fmt == "stl":
            raise OSError(28, "No space left on device")
        return real(fmt, part, built, path, unit)

    monkeypatch.setattr(pipeline, "_export", export)
    rec = pipeline.process_part(_sphere_part(), tmp_path, formats=("step", "stl"))
    assert rec.status == "failed" and "export stl: OSError" in rec.reason
    assert rec.files == {} and rec.step is None
    assert not list(tmp_path.glob("ball.*"))


def test_book_mismatch_fails_the_part(tmp_path, fake_kernel):
    part = _sphere_part(book=(ps.BookValue("Q(pi/2, 0)", (math.pi / 2, 0.0), (0, 2, 0), (0.0, 2.5, 0.0)),))
    rec = pipeline.process_part(part, None)
    assert rec.status == "failed" and rec.reason.startswith("book value Q(pi/2, 0): computed")


def test_check_only_writes_nothing(tmp_path, fake_kernel, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rec = pipeline.process_part(_sphere_part(), None)
    assert rec.status == "passed" and rec.files == {} and rec.pictures == {}
    assert list(tmp_path.iterdir()) == []
    assert not [c for c in fake_kernel if c[0] == "export"]


def test_process_part_validates_its_arguments(tmp_path):
    with pytest.raises(ValueError, match="part: expected a parasurf.Part"):
        pipeline.process_part("ball", tmp_path)
    with pytest.raises(ValueError, match="formats: expected entries of step, stl, gltf, got 'obj'"):
        pipeline.process_part(_sphere_part(), tmp_path, formats=("obj",))
    with pytest.raises(ValueError, match="unit: expected one of mm, inch, m, got 'ft'"):
        pipeline.process_part(_sphere_part(), tmp_path, unit="ft")
    assert list(tmp_path.iterdir()) == []


def test_surface_types_of_a_sphere_are_elliptic(fake_kernel):
    # K = 1/r^2 > 0 everywhere on a sphere (Table 6-2: elliptic).
    rec = pipeline.process_part(_sphere_part(), None)
    assert rec.surface_types == {"elliptic": 1.0}


def test_projection_fallback_measures_distance(tmp_path):
    # A sphere of radius 2 against a B-rep sphere of radius 2.5: every sample is 0.5 away.
    import build123d as bd

    us, vs, d = pipeline._project_distances(bd.Solid.make_sphere(2.5), ps.Sphere(2.0), (5, 6))
    assert us.shape == (5,) and vs.shape == (6,) and d.shape == (5, 6)
    assert np.allclose(d, 0.5, atol=1e-7)


# ---------------------------------------------------------------------------
# run
# ---------------------------------------------------------------------------
def test_run_writes_report_and_counts(tmp_path, fake_kernel):
    a = script(tmp_path, "good")
    b = script(tmp_path, "bad", opts={"fake_fail": True})
    c = script(tmp_path, "known", opts={"fake_fail": True}, flag="known defect")
    out = tmp_path / "out" / "nested"
    rep = pipeline.run([a, b, c], out, progress=False)
    s = rep["summary"]
    assert (s["total"], s["passed"], s["failed"], s["flagged"], s["ok"]) == (3, 1, 1, 1, False)
    data = json.loads((out / "report.json").read_text())
    assert [p["name"] for p in data["parts"]] == ["good", "bad", "known"]
    assert data["parts"][0]["step"] == "good.step"  # relative to the report
    assert (out / "report.html").read_text().count("<section") == 3


def test_progress_bar_on_stream(tmp_path, fake_kernel):
    stream = io.StringIO()
    pipeline.run([script(tmp_path, "one"), script(tmp_path, "two")], None, progress=True, stream=stream)
    text = stream.getvalue()
    assert "\r[" in text and "2/2" in text and "one" in text and "two" in text and text.endswith("\n")
    lines = io.StringIO()  # a StringIO is no TTY: no bar by default, a line per finished part (issue 8)
    pipeline.run([script(tmp_path, "one"), script(tmp_path, "two")], None, stream=lines)
    got = lines.getvalue().splitlines()
    assert "\r" not in lines.getvalue() and len(got) == 2
    assert re.fullmatch(r"parasurf: \[1/2\] one passed in \d+\.\d s", got[0]), got
    assert re.fullmatch(r"parasurf: \[2/2\] two passed in \d+\.\d s", got[1]), got
    quiet = io.StringIO()
    pipeline.run([script(tmp_path, "one")], None, stream=quiet, progress=False)
    assert quiet.getvalue() == ""


def test_run_user_errors_leave_no_output(tmp_path, fake_kernel):
    out = tmp_path / "out"
    good = script(tmp_path, "good")
    bad = _write(tmp_path / "raises.py", "raise RuntimeError('no')\n")
    with pytest.raises(UserError, match=r"raises\.py:1: RuntimeError: no"):
        pipeline.run([good, bad], out)
    dup = script(tmp_path, "good", file="again.py")
    with pytest.raises(UserError, match="'good' is also used in"):
        pipeline.run([good, dup], out)
    assert not out.exists()
    assert not [c for c in fake_kernel if c[0] == "build"]


def test_run_unwritable_outdir(tmp_path, fake_kernel):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(UserError, match="cannot write the output folder"):
        pipeline.run([script(tmp_path)], blocker / "sub")
    with pytest.raises(UserError, match="exists and is not a folder"):
        pipeline.run([script(tmp_path)], blocker)
    assert not [c for c in fake_kernel if c[0] == "build"]


def test_deviation_map_uses_the_checks_per_sample_distances(tmp_path, fake_kernel, monkeypatch):
    # When the check report carries distances for its linspace grid, no projection is made.
    def check(part, built, samples):
        rep = _check_report(samples=samples)
        rep.distances = np.full(samples, 1e-13)
        return rep

    def no_projection(*a):
        raise AssertionError("projected although the check report has distances")

    monkeypatch.setattr(pipeline, "_check", check)
    monkeypatch.setattr(pipeline, "_project_distances", no_projection)
    rec = pipeline.process_part(_sphere_part(samples=(8, 9)), tmp_path, formats=())
    assert rec.picture_problems == []
    assert rec.picture_sources == {"deviation": "cross-check samples, 8x9"}


def test_deviation_map_falls_back_to_projection(tmp_path, fake_kernel):
    rec = pipeline.process_part(_sphere_part(), tmp_path, formats=())
    assert rec.picture_sources["deviation"].startswith("OpenCascade projection")


def test_independent_projection_catches_what_the_check_missed(tmp_path, fake_kernel):
    # The stand-in check passes, but the B-rep is a sphere of radius 2.001 against the analytic
    # radius 2: every sample is 1e-3 off, far over the 4e-9 bound.
    rec = pipeline.process_part(_sphere_part(build_options={"fake_radius": 2.001}), None)
    assert rec.check_passed is True  # what the check said
    assert rec.status == "failed" and rec.passed is False  # what the part is
    assert rec.independent.grid == [16, 16] and rec.independent.unmeasured == 0
    assert rec.independent.max_distance == pytest.approx(1e-3, abs=1e-9)
    assert "independent projection" in rec.reason and "exceeds the bound 4e-09" in rec.reason


def test_status_and_passed_cannot_disagree(tmp_path, fake_kernel):
    # The bug this guards against: the check passed, the independent projection did not, and the
    # part came out with status "failed" but passed true. One rule (record.decide) now gives both.
    cases = {
        "ok": _sphere_part(),
        "check_fails": _sphere_part(build_options={"fake_fail": True}),
        "independent_fails": _sphere_part(build_options={"fake_radius": 2.001}),
        "flagged_fails": _sphere_part(build_options={"fake_fail": True}, flag="known"),
        "flagged_passes": _sphere_part(flag="known"),
        "build_raises": _sphere_part(build_options={"fake_raise": True}),
        "export_raises": _sphere_part(build_options={"fake_export_raise": True}),
    }
    seen = {}
    for label, part in cases.items():
        rec = pipeline.process_part(part, tmp_path / label, formats=("step",), pictures=False)
        d = rec.to_dict()
        assert rec.passed is (rec.status is Status.PASSED), label
        assert d["passed"] is (d["status"] == "passed"), label
        assert (d["status"], d["reason"], d["unexpected_pass"]) == (rec.status.value, rec.reason, rec.unexpected_pass)
        seen[label] = d["status"]
    assert seen == {"ok": "passed", "check_fails": "failed", "independent_fails": "failed",
                    "flagged_fails": "flagged", "flagged_passes": "passed", "build_raises": "failed",
                    "export_raises": "failed"}


def test_decide_is_the_one_status_rule():
    d = decide([], None)
    assert (d.status, d.reason, d.unexpected_pass) == (Status.PASSED, "", False)
    d = decide([], "x")
    assert (d.status, d.reason, d.unexpected_pass) == (Status.PASSED, "flagged (x) but passed", True)
    d = decide(["a", "b"], "x")
    assert (d.status, d.reason, d.unexpected_pass) == (Status.FLAGGED, "x", False)
    d = decide(["a", "b"], None)
    assert (d.status, d.reason, d.unexpected_pass) == (Status.FAILED, "a; b", False)
    assert Status.FAILED == "failed" and [s.value for s in Status] == ["passed", "flagged", "failed"]


def test_record_to_dict_carries_every_report_field(fake_kernel):
    from parasurf.app.record import PART_FIELDS

    rec = pipeline.process_part(_sphere_part(), None)
    assert isinstance(rec, PartRecord)
    d = rec.to_dict()
    assert list(d)[:len(PART_FIELDS)] == list(PART_FIELDS)
    assert d["independent"]["grid"] == [16, 16] and d["book"] == []
    assert d["check_passed"] is True and d["passed"] is True and d["step"] is None
    json.dumps(d, allow_nan=False)


def test_independent_projection_agrees_on_an_exact_sphere(fake_kernel):
    rec = pipeline.process_part(_sphere_part(), None)
    assert rec.status == "passed"
    assert rec.independent.max_distance < 1e-12


def test_run_folder_failing_midway_is_a_user_error(tmp_path, fake_kernel, monkeypatch):
    def full(path, data):
        raise OSError(28, "No space left on device", str(path))

    monkeypatch.setattr(pipeline, "_write_bytes", full)
    with pytest.raises(UserError, match="cannot write \\(No space left on device, .*ball-surface.png\\)"):
        pipeline.run([script(tmp_path)], tmp_path / "out")


# ---------------------------------------------------------------------------
# the real kernel: the solid's figures, what --samples caps, stage times (issue 8)
# ---------------------------------------------------------------------------
BUSHING_SCRIPT = """\
import parasurf as ps
PROFILE = [(5, 0, 0), (12, 0, 0), (12, 0, 3), (7, 0, 3), (7, 0, 15), (5, 0, 15)]
PARTS = [ps.Part("bushing", ps.Revolution(ps.Polyline(PROFILE, closed=True), axis_point=(0, 0, 0),
                                          axis_direction=(0, 0, 1)), description="flanged bushing")]
"""


@pytest.mark.parametrize("cap", [(5, 5), (64, 64)])
def test_flanged_bushing_passes_whatever_the_samples_cap(tmp_path, cap):
    # Pappus on the meridian's two rectangles (flange r 5..12 x 3, shank r 5..7 x 12); area: three
    # cylinders and three annuli
    volume = math.pi * ((12 ** 2 - 5 ** 2) * 3 + (7 ** 2 - 5 ** 2) * 12)
    area = (2 * math.pi * (12 * 3 + 7 * 12 + 5 * 15)
            + math.pi * ((12 ** 2 - 5 ** 2) + (12 ** 2 - 7 ** 2) + (7 ** 2 - 5 ** 2)))
    report = pipeline.run([_write(tmp_path / "bushing.py", BUSHING_SCRIPT)], None, samples=cap, progress=False,
                          command="check")
    (p,) = report["parts"]
    assert p["status"] == "passed", p["reason"]
    assert p["samples"] == list(cap)
    assert abs(p["volume_analytic"] - volume) <= 1e-12 * volume and abs(p["area_analytic"] - area) <= 1e-12 * area
    assert abs(p["volume_brep"] - volume) <= 1e-9 * volume and abs(p["area_brep"] - area) <= 1e-9 * area
    assert p["measures"]["scope"] == "solid" and p["measures"]["analytic_method"] == "pappus"


def test_thickened_part_reports_the_solids_figures_and_every_stage_time(tmp_path):
    # a 1.5 mm conical wall: Pappus on the t x slant rectangle offset along the unit normal (n_r, n_z)
    surface = ps.Revolution(ps.Line([20, 0, 0], [12, 0, 15]), axis_point=(0, 0, 0), axis_direction=(0, 0, 1))
    n_r = surface.normal(0.5, 0.0)[0]
    slant, t = math.hypot(8, 15), 1.5
    volume = 2 * math.pi * slant * t * (16 + 0.5 * t * n_r)
    part = ps.Part("wall", surface, thickness=t, description="conical wall")
    rec = pipeline.process_part(part, tmp_path, formats=("step", "stl"), pictures=False)
    assert rec.status == "passed", rec.reason
    assert abs(rec.volume_analytic - volume) <= 1e-12 * volume
    assert rec.measures["analytic_method"] == "steiner"
    formula = rec.exports["step"]["items"][0]["formula"]
    assert formula["volume"] == rec.volume_analytic and formula["file_volume"] <= 1e-9
    assert {"book", "build", "check", "check_projection", "check_measures", "independent", "export_step",
            "export_stl", "export", "surface_types", "total"} <= set(rec.timings)
    assert all(isinstance(v, float) and v >= 0 for v in rec.timings.values())


# ---------------------------------------------------------------------------
# the STL written while the STEP file's re-read child reads (kernel.isolated_read.meanwhile)
# ---------------------------------------------------------------------------
def _cylinder_part():
    return ps.Part(name="can", surface=ps.Cylinder(3.0, 5.0), solid=True, samples=(12, 12))


def test_stl_is_written_while_the_step_file_is_read_back(tmp_path, monkeypatch):
    from parasurf.kernel import isolated_read

    seen = []
    take = isolated_read._take_meanwhile

    def recording():
        work = take()
        seen.append((work is not None, sorted(p.name for p in tmp_path.iterdir() if p.suffix in (".stl", ".step"))))
        return work
    monkeypatch.setattr(isolated_read, "_take_meanwhile", recording)
    rec = pipeline.process_part(_cylinder_part(), tmp_path, formats=("step", "stl"), pictures=False)
    assert rec.status == "passed", rec.reason
    # the first read back had work to do, and neither file was there yet (both appear after it)
    assert seen[0] == (True, [])
    assert sorted(rec.files) == ["step", "stl"] and (tmp_path / "can.stl").is_file() and (tmp_path / "can.step").is_file()
    assert rec.exports["stl"]["triangles"] > 0 and rec.exports["step"]["verified"]
    assert 0 < rec.timings["export_step"] < rec.timings["export"]


def test_a_step_file_that_fails_its_check_leaves_no_stl(tmp_path, monkeypatch):
    from parasurf.io import step
    from parasurf.kernel import isolated_read

    def unreadable(tmp):
        work = isolated_read._take_meanwhile()
        if work is not None:
            work()              # the STL is written, as it would be while the child reads
        raise KernelError("STEPControl_Reader", "the file does not read")
    monkeypatch.setattr(step, "_reread_step", unreadable)
    rec = pipeline.process_part(_cylinder_part(), tmp_path, formats=("step", "stl"), pictures=False)
    assert rec.status == "failed" and "export step" in rec.reason
    assert rec.files == {} and not list(tmp_path.glob("can.*"))


_TWO_RUNS = r"""
import sys
from pathlib import Path
from parasurf.app import pipeline
script, out = Path(sys.argv[1]), Path(sys.argv[2])
for _ in range(2):
    report = pipeline.run([script], out, formats=("stl",), samples=(8, 8), jobs=1, pictures=False)
    print(report["summary"]["ok"], flush=True)
"""


def test_two_runs_in_one_process_write_the_same_folder(tmp_path):
    # The folder lock of the first run is gone when it ends, although the Boolean check's helper
    # process was forked while the run held it (a helper that kept the descriptor kept the lock).
    # In a fresh process: there the helper is forked during the first run.
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "examples" / "fig6_01_cylinder.py"
    env = {**os.environ, "PARASURF_LOCK_WAIT": "0"}      # a held lock is an error at once
    done = subprocess.run([sys.executable, "-c", _TWO_RUNS, str(script), str(tmp_path / "out")], capture_output=True,
                          text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["True", "True"]
