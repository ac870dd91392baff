"""The ``parasurf`` command line: user errors, exit codes, --json, check/gallery commands.

Most tests call :func:`parasurf.app.cli.main` in-process with stand-in kernel stages (as in
tests/test_pipeline.py) to pin the command line's behaviour; a few run the installed
console script in a subprocess to prove there is no traceback at the real entry point.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import types
from pathlib import Path

import pytest

from parasurf.app import cli, parallel, pipeline
from parasurf.app.report_json import PART_FIELDS
from parasurf.check import CheckReport

REPO = Path(__file__).resolve().parents[1]
CONSOLE = Path(sys.executable).with_name("parasurf")


@pytest.fixture
def fake_kernel(monkeypatch):
    """Stand-ins for build / check / export; ``build_options={"fake_fail": True}`` fails the check."""
    import build123d as bd

    def build(part):
        # the B-rep of the part's own sphere, as a real build would make it
        return types.SimpleNamespace(shape=bd.Solid.make_sphere(part.surface.r), exact=True, tolerance=1e-7,
                                     kind="sphere", notes=())

    def check(part, built, samples):
        fail = bool(part.build_options.get("fake_fail"))
        r = part.surface.r
        return CheckReport(
            samples=tuple(samples), n_points=samples[0] * samples[1], size=2 * r, tolerance=2e-9 * r, exact=True,
            max_distance=0.1 if fail else 1e-12, rms_distance=1e-13, max_normal_angle=0.0,
            max_curvature_error=0.0, area_analytic=4 * math.pi * r**2, area_brep=4 * math.pi * r**2,
            area_error=0.0, volume_analytic=4 / 3 * math.pi * r**3, volume_brep=4 / 3 * math.pi * r**3,
            volume_error=0.0, valid=True, passed=not fail,
            reasons=["max distance 0.1 > bound 4e-9"] if fail else [])

    def export(fmt, part, built, path, unit):
        path.write_text(f"{fmt} {unit}\n")

    monkeypatch.setattr(pipeline, "_build", build)
    monkeypatch.setattr(pipeline, "_check", check)
    monkeypatch.setattr(pipeline, "_export", export)
    # The stand-ins live in this process: keep the parts in it (--jobs 1), not in worker processes.
    monkeypatch.setattr(parallel, "default_jobs", lambda: 1)


def part_script(folder: Path, name="ball", opts=None, flag=None, file=None) -> Path:
    path = folder / (file or f"{name}.py")
    path.write_text(
        "import parasurf as ps\n"
        f"PARTS = [ps.Part(name={name!r}, surface=ps.Sphere(2.0), description='ball', equations=('6-2',),\n"
        f"                 build_options={opts or {}!r}, flag={flag!r})]\n")
    return path


def one_line_error(capsys, code, *needles):
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


# ---------------------------------------------------------------------------
# user errors: one line, exit 2, no traceback, no output
# ---------------------------------------------------------------------------
def test_missing_file(tmp_path, capsys, fake_kernel):
    out = tmp_path / "out"
    code = cli.main(["build", str(tmp_path / "nope.py"), "-o", str(out)])
    one_line_error(capsys, code, "nope.py: no such file")
    assert not out.exists()


def test_script_that_raises(tmp_path, capsys, fake_kernel):
    bad = tmp_path / "bad.py"
    bad.write_text("import parasurf as ps\n\nPARTS = [ps.Part(name='b', surface=ps.Sphere(-2.0))]\n")
    out = tmp_path / "out"
    code = cli.main(["build", str(part_script(tmp_path)), str(bad), "-o", str(out)])
    line = one_line_error(capsys, code, f"{bad.resolve()}:3: ValueError:")
    assert line.startswith("parasurf: error: ")
    assert not out.exists()  # the good script before it was not processed either


def test_script_without_parts(tmp_path, capsys, fake_kernel):
    empty = tmp_path / "empty.py"
    empty.write_text("x = 1\n")
    one_line_error(capsys, cli.main(["check", str(empty)]), "defines neither a PARTS list nor a parts() function")


def test_unwritable_output(tmp_path, capsys, fake_kernel):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    code = cli.main(["build", str(part_script(tmp_path)), "-o", str(blocker / "out")])
    one_line_error(capsys, code, "cannot write the output folder")
    assert blocker.read_text() == "not a folder"
    assert not list(tmp_path.glob("*.step"))


@pytest.mark.parametrize("argv, needle", [
    (["build"], "the following arguments are required: PART.py"),
    (["build", "x.py", "--format", "step,obj"], "expected a comma-separated list of step, stl, gltf"),
    (["build", "x.py", "--unit", "furlong"], "invalid choice: 'furlong'"),
    (["build", "x.py", "--samples", "1x4"], "expected N or NxM"),
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    ([], "expected a command"),
    (["check", "x.py", "-o", "out"], "unrecognized arguments: -o out"),
])
def test_bad_options(tmp_path, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(tmp_path)
    one_line_error(capsys, cli.main(argv), needle)
    assert list(tmp_path.iterdir()) == []


def test_gallery_without_examples_folder(tmp_path, capsys):
    one_line_error(capsys, cli.main(["gallery", "--examples", str(tmp_path / "none"), "-o", str(tmp_path / "o")]),
                   "no examples folder there")


# ---------------------------------------------------------------------------
# exit codes and output
# ---------------------------------------------------------------------------
def test_build_passes_exit_0_and_writes(tmp_path, capsys, fake_kernel):
    out = tmp_path / "out"
    code = cli.main(["build", str(part_script(tmp_path)), "-o", str(out), "--format", "step,gltf", "--unit", "inch"])
    stdout, stderr = capsys.readouterr()
    assert code == 0
    assert (out / "ball.step").read_text() == "step inch\n" and (out / "ball.glb").exists()
    assert not (out / "ball.stl").exists()
    assert (out / "report.json").exists() and (out / "report.html").exists()
    # no TTY: no progress bar, a line per finished part (issue 8)
    assert "passed" in stdout and "ball" in stdout and "\r" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("parasurf: [1/1] ball passed in "), stderr


def test_failing_check_exit_1(tmp_path, capsys, fake_kernel):
    code = cli.main(["build", str(part_script(tmp_path, opts={"fake_fail": True})), "-o", str(tmp_path / "o")])
    stdout, _ = capsys.readouterr()
    assert code == 1
    assert "failed" in stdout and "max distance 0.1 > bound 4e-9" in stdout


def test_flagged_part_does_not_fail_the_run(tmp_path, capsys, fake_kernel):
    s = part_script(tmp_path, opts={"fake_fail": True}, flag="known: self-intersects")
    code = cli.main(["check", str(s), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["parts"][0]["status"] == "flagged" and data["parts"][0]["reason"] == "known: self-intersects"


def test_check_json_schema_and_writes_nothing(tmp_path, capsys, monkeypatch, fake_kernel):
    monkeypatch.chdir(tmp_path)
    a = part_script(tmp_path, "first")
    b = part_script(tmp_path, "second", opts={"fake_fail": True})
    code = cli.main(["check", str(a), str(b), "--json", "--no-progress"])
    stdout, stderr = capsys.readouterr()
    assert code == 1 and stderr == ""
    data = json.loads(stdout)
    assert data["command"] == "check"
    assert [p["name"] for p in data["parts"]] == ["first", "second"]
    for p in data["parts"]:
        assert set(PART_FIELDS) <= set(p)
        assert p["step"] is None and p["files"] == {} and p["pictures"] == {}
    assert [p["status"] for p in data["parts"]] == ["passed", "failed"]
    s = data["summary"]
    assert (s["total"], s["passed"], s["failed"], s["flagged"], s["ok"]) == (2, 1, 1, 0, False)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["first.py", "second.py"]


def test_progress_on_request_goes_to_stderr(tmp_path, capsys, fake_kernel):
    code = cli.main(["check", str(part_script(tmp_path)), "--json", "--progress"])
    stdout, stderr = capsys.readouterr()
    assert code == 0
    json.loads(stdout)  # stdout is pure JSON
    assert "1/1" in stderr and "ball" in stderr


def test_gallery_runs_every_script_of_a_folder(tmp_path, capsys, fake_kernel):
    ex = tmp_path / "ex"
    ex.mkdir()
    part_script(ex, "one")
    part_script(ex, "two")
    (ex / "_helper.py").write_text("raise RuntimeError('helpers are not part scripts')\n")
    out = tmp_path / "gal"
    code = cli.main(["gallery", "--examples", str(ex), "-o", str(out), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["command"] == "gallery"
    assert [p["name"] for p in data["parts"]] == ["one", "two"]
    assert json.loads((out / "report.json").read_text())["summary"]["total"] == 2


def test_default_examples_is_the_repository_folder():
    assert cli.default_examples() == REPO / "examples"


# ---------------------------------------------------------------------------
# the installed console script
# ---------------------------------------------------------------------------
def _console(*args, cwd):
    return subprocess.run([str(CONSOLE), *args], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_console_script_user_error_has_no_traceback(tmp_path):
    assert CONSOLE.exists(), f"console script missing at {CONSOLE}"
    res = _console("build", "missing.py", cwd=tmp_path)
    assert res.returncode == 2
    assert res.stdout == ""
    assert res.stderr.strip() == "parasurf: error: missing.py: no such file"
    assert not (tmp_path / "out").exists()


def test_console_script_help(tmp_path):
    res = _console("--help", cwd=tmp_path)
    assert res.returncode == 0 and "gallery" in res.stdout and "build" in res.stdout


def test_json_stdout_stays_clean_of_prints(tmp_path, capfd, fake_kernel):
    # A part script that prints, and a C-level write to file descriptor 1 as OpenCascade's
    # messages are: with --json both go to stderr and stdout holds the report alone.
    s = tmp_path / "chatty.py"
    s.write_text("import os\nimport parasurf as ps\nprint('hello from the script')\n"
                 "os.write(1, b'kernel says hi\\n')\n"
                 "PARTS = [ps.Part(name='chatty', surface=ps.Sphere(1.0))]\n")
    code = cli.main(["check", str(s), "--json"])
    out, err = capfd.readouterr()
    assert code == 0
    assert json.loads(out)["parts"][0]["name"] == "chatty"
    assert "hello from the script" in err and "kernel says hi" in err


def test_console_script_check_json_on_a_real_example(tmp_path):
    # End to end through the real kernel: the cylinder of Fig. 6-1 (Eq. 6-1), an exact build.
    res = _console("check", str(REPO / "examples" / "fig6_01_cylinder.py"), "--json", cwd=tmp_path)
    data = json.loads(res.stdout)
    part = data["parts"][0]
    assert res.returncode == (0 if data["summary"]["ok"] else 1)
    assert part["name"] == "fig6_01_cylinder" and part["exact"] is True
    assert part["status"] == "passed", part["reason"]
    assert part["max_distance"] < 1e-9 * part["size"]
    assert list(tmp_path.iterdir()) == []  # check writes nothing


def test_samples_option_caps_the_check_grid(tmp_path, capsys, fake_kernel):
    code = cli.main(["check", str(part_script(tmp_path)), "--samples", "8x6", "--json"])
    assert code == 0
    assert json.loads(capsys.readouterr().out)["parts"][0]["samples"] == [8, 6]
    code = cli.main(["check", str(part_script(tmp_path)), "--samples", "5", "--json"])
    assert json.loads(capsys.readouterr().out)["parts"][0]["samples"] == [5, 5]
