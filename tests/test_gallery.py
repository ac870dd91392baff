"""The gallery end to end: every bundled example through the real kernel, once per session.

The run goes through :func:`parasurf.app.pipeline.run` (not a subprocess) into a temporary
folder; the tests then check its outcome independently of the code that produced it:

* every part passed, or is flagged with its reason;
* every STEP file read back by OpenCascade (a reader of its own here, not parasurf's)
  has the volume the report states, and by **arris** (a STEP reader and B-rep kernel that
  does not use OpenCascade) solid volumes equal to the analytic ones to 1e-6;
* report.json carries every field; the pictures are PNGs;
* report.html renders in a real headless browser (Debian's chromium) into a non-blank
  page whose DOM holds every part's name and its pictures.
"""
from __future__ import annotations

import functools
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

from parasurf.app import pictures as _pictures
from parasurf.app.cli import example_scripts
from parasurf.app.pipeline import run
from parasurf.app.report_json import PART_FIELDS

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"
REL = 1e-6


@pytest.fixture(scope="session")
def gallery(tmp_path_factory):
    out = tmp_path_factory.mktemp("gallery")
    report = run(example_scripts(EXAMPLES), out, formats=("step", "stl"), progress=False, command="gallery")
    return out, report


def _parts_with_step(gallery):
    out, report = gallery
    return [(p, out / p["step"]) for p in report["parts"] if p.get("step")]


def test_gallery_has_parts(gallery):
    _, report = gallery
    assert report["summary"]["total"] == len(report["parts"]) >= len(example_scripts(EXAMPLES))


def test_every_part_passed_or_flagged_with_a_reason(gallery):
    _, report = gallery
    bad = [f"{p['name']}: {p['reason']}" for p in report["parts"] if p["status"] not in ("passed", "flagged")]
    assert not bad, "failed parts:\n" + "\n".join(bad)
    for p in report["parts"]:
        if p["status"] == "flagged":
            assert p["flag"] and p["reason"] == p["flag"]
    assert report["summary"]["ok"] is True


def test_passed_parts_have_their_step_file(gallery):
    out, report = gallery
    for p in report["parts"]:
        if p["status"] == "passed":
            assert p["step"] == f"{p['name']}.step" and (out / p["step"]).is_file(), p["name"]


@functools.cache
def _occ_file(path: Path) -> tuple[int, float, float, int, int]:
    """(solid count, volume, area, B-spline poles, heavy faces) of a STEP file read by OpenCascade's
    plain STEP reader (read once per file and shared by the tests). Heavy faces, for arris: offset
    surfaces and surfaces of revolution of a B-spline profile of degree over
    :data:`ARRIS_LIGHT_PROFILE_DEGREE`.

    Measured with :func:`parasurf.io.step.props`: OCCT's Gauss integration over the faces cut
    at their knots, since on whole B-spline faces OCCT's GProp misses by up to 1e-5 (the
    bottle's volume by 2.5e-5), more than the 1e-6 this test holds the file to.
    """
    from OCP.BRep import BRep_Tool
    from OCP.GeomAbs import (
        GeomAbs_BSplineCurve,
        GeomAbs_BSplineSurface,
        GeomAbs_OffsetSurface,
        GeomAbs_SurfaceOfRevolution,
    )
    from OCP.GeomAdaptor import GeomAdaptor_Surface
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE, TopAbs_SOLID
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from parasurf.io import step as _step

    reader = STEPControl_Reader()
    assert reader.ReadFile(str(path)) == IFSelect_RetDone, f"OpenCascade cannot read {path}"
    reader.TransferRoots()
    shape = reader.OneShape()
    n_solids = poles = offsets = 0
    explorer = TopExp_Explorer(shape, TopAbs_SOLID)
    while explorer.More():
        n_solids += 1
        explorer.Next()
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        surface = GeomAdaptor_Surface(BRep_Tool.Surface_s(TopoDS.Face_s(explorer.Current())))
        if surface.GetType() == GeomAbs_BSplineSurface:
            poles += surface.NbUPoles() * surface.NbVPoles()
        offsets += surface.GetType() == GeomAbs_OffsetSurface or (
            surface.GetType() == GeomAbs_SurfaceOfRevolution
            and surface.BasisCurve().GetType() == GeomAbs_BSplineCurve
            and surface.BasisCurve().Degree() > ARRIS_LIGHT_PROFILE_DEGREE)
        explorer.Next()
    props = _step.props(shape)
    return n_solids, (props.volume or 0.0), props.area, poles, offsets


def _occ_read(path: Path) -> tuple[int, float, float]:
    """(solid count, volume, area) of a STEP file read by OpenCascade (see :func:`_occ_file`)."""
    return _occ_file(path)[:3]


def test_step_files_reread_by_opencascade(gallery):
    problems = []
    for p, path in _parts_with_step(gallery):
        n_solids, volume, area = _occ_read(path)
        if p["volume_brep"] is not None:
            if n_solids == 0:
                problems.append(f"{p['name']}: no solid read back, the report has volume {p['volume_brep']}")
            elif abs(volume - p["volume_brep"]) > REL * abs(p["volume_brep"]):
                problems.append(f"{p['name']}: volume read back {volume!r}, report {p['volume_brep']!r}")
        if p["area_brep"] is not None:
            # area_brep is of the faces carrying the surface; a solid may add caps.
            if n_solids == 0 and abs(area - p["area_brep"]) > REL * p["area_brep"]:
                problems.append(f"{p['name']}: area read back {area!r}, report {p['area_brep']!r}")
            if area < p["area_brep"] * (1 - REL):
                problems.append(f"{p['name']}: area read back {area!r} is less than the report's {p['area_brep']!r}")
    assert not problems, "\n".join(problems)


#: what arris reads and measures in seconds: at most this many B-spline poles in a file, no offset
#: faces and no surface of revolution of a curve of degree over 3. Past it arris needs minutes a file
#: (the fitted sweeps and walls: 68 s for the funnel's revolved degree-5 wall profiles, 158 s for the
#: duct wall's 2610 poles, 510 s for the hull's 3286, on this machine); ``make test-heavy`` reads those.
ARRIS_LIGHT_POLES = 1000
ARRIS_LIGHT_PROFILE_DEGREE = 3
#: seconds one arris read may take before it counts as a hang (the light files take under 5 s)
ARRIS_TIMEOUT = 300.0

_ARRIS_CHILD = """
import json, sys, arris
model = arris.Model()
try:
    read = model.read_step(open(sys.argv[1]).read(), length_unit="mm", heal=False)
except arris.StepError as exc:
    print(json.dumps({"problem": f"arris cannot read the file: {type(exc).__name__}: {exc}"}))
    raise SystemExit
refused = [" ".join(s.refusal.message.split())[:160] for s in read.solids if not s.ok]
bodies = [s.body for s in read.solids if s.ok and model.body_kind(s.body) == "solid"]
volumes = [model.mass_properties(b).volume for b in bodies]
print(json.dumps({"problem": f"arris refused a solid: {'; '.join(refused)}" if refused else None,
                  "volume": sum(volumes) if volumes else None}))
"""


def _light(path: Path) -> bool:
    poles, offsets = _occ_file(path)[3:]
    return poles <= ARRIS_LIGHT_POLES and not offsets


def _arris_volume(path: Path, timeout: float) -> tuple[float | None, str | None]:
    """(solid volume, problem) of ``path`` read by arris in a child process, without healing.

    ``heal=False``: a vertex or edge off its faces, or a face turned against its neighbours, is
    refused rather than repaired -- a file meant for another CAD must not need repair. The child
    process bounds a hang or a crash to ``timeout`` seconds and a one-line problem.
    """
    try:
        done = subprocess.run([sys.executable, "-c", _ARRIS_CHILD, str(path)], capture_output=True,
                              text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, f"arris did not finish within {timeout:g} s"
    if done.returncode != 0:
        return None, f"arris exited {done.returncode}: {done.stderr.strip()[-300:]}"
    result = json.loads(done.stdout.strip().splitlines()[-1])
    return result.get("volume"), result["problem"]


def _arris_problems(p: dict, path: Path, got: float | None) -> list[str]:
    if got is None:
        return [f"{p['name']}: arris read no solid, the report has volume {p['volume_brep']}"]
    out = []
    _, occ_volume, _ = _occ_read(path)
    if abs(got - occ_volume) > REL * abs(occ_volume):
        out.append(f"{p['name']}: arris volume {got!r}, OpenCascade {occ_volume!r}")
    if p["volume_analytic"] is not None and abs(got - p["volume_analytic"]) > REL * abs(p["volume_analytic"]):
        out.append(f"{p['name']}: arris volume {got!r}, analytic {p['volume_analytic']!r}")
    return out


def _arris_check(gallery, select, timeout: float = ARRIS_TIMEOUT) -> tuple[list[str], int]:
    """(problems, solids compared) over the gallery parts for which ``select(part, path)`` holds."""
    problems, seen = [], 0
    for p, path in _parts_with_step(gallery):
        if not select(p, path):
            continue
        got, problem = _arris_volume(path, timeout)
        if problem:
            problems.append(f"{p['name']}: {problem}")
        elif p["volume_brep"] is not None:
            seen += 1
            problems += _arris_problems(p, path, got)
    return problems, seen


def test_step_files_read_by_arris(gallery):
    """Every exact part, and every fitted part light enough for arris to read in seconds."""
    problems, seen = _arris_check(gallery, lambda p, path: p["exact"] or _light(path))
    assert not problems, "\n".join(problems)
    assert seen >= 10, f"only {seen} solids compared with arris"


@pytest.mark.heavy
def test_step_files_read_by_arris_in_full(gallery):
    """The fitted parts the test above leaves out, read and measured by arris to the end (minutes each)."""
    problems, seen = _arris_check(gallery, lambda p, path: not (p["exact"] or _light(path)), timeout=3600.0)
    assert not problems, "\n".join(problems)
    assert seen > 0


def test_report_json_fields(gallery):
    out, report = gallery
    data = json.loads((out / "report.json").read_text())
    assert data == json.loads(json.dumps(report))
    assert data["command"] == "gallery"
    for p in data["parts"]:
        missing = set(PART_FIELDS) - set(p)
        assert not missing, f"{p['name']}: missing {sorted(missing)}"
        assert p["status"] in ("passed", "flagged", "failed")
        for b in p["book"]:
            assert set(b) >= {"label", "params", "book", "expected", "computed", "erratum"}
            assert len(b["computed"]) == len(b["expected"]) == 3
        for kind in ("surface", "deviation", "types"):
            png = (out / p["pictures"][kind]).read_bytes()
            assert _pictures.png_size(png) == (320, 240), (p["name"], kind)
        assert p["timings"]["total"] > 0
    s = data["summary"]
    assert s["total"] == len(data["parts"])
    assert s["passed"] + s["flagged"] + s["failed"] == s["total"]
    assert s["output_bytes"] > 0 and s["slowest"]["name"] in {p["name"] for p in data["parts"]}
    # Book values are reported where the examples print them, errata included.
    assert any(b["erratum"] for p in data["parts"] for b in p["book"])


# ---------------------------------------------------------------------------
# the page in a real browser
# ---------------------------------------------------------------------------
CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)


def _chromium(*args, timeout=180):
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed but CI is set (.ci/run installs Debian's chromium)")
        pytest.skip("chromium is not installed (apt-get install chromium); CI installs it")
    with tempfile.TemporaryDirectory(prefix="parasurf-chromium-") as profile:
        cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               f"--user-data-dir={profile}", *args]
        return subprocess.run(cmd, capture_output=True, timeout=timeout)


def test_report_html_in_headless_browser(gallery, tmp_path):
    import matplotlib.image as mpimg

    out, report = gallery
    page = (out / "report.html").resolve().as_uri()
    shot = tmp_path / "report.png"
    res = _chromium(f"--screenshot={shot}", "--window-size=1280,2000", page)
    assert res.returncode == 0, res.stderr.decode(errors="replace")[-2000:]
    assert shot.is_file() and shot.stat().st_size > 0
    img = mpimg.imread(io.BytesIO(shot.read_bytes()), format="png")
    assert img.shape[:2] == (2000, 1280)
    rgb = img[..., :3]
    # Not blank: the page has a dark header, white cards and coloured pictures.
    assert float(rgb.std()) > 0.05
    assert len(np.unique((rgb.reshape(-1, 3) * 255).astype(np.uint8), axis=0)) > 200

    dom = _chromium("--dump-dom", page)
    assert dom.returncode == 0, dom.stderr.decode(errors="replace")[-2000:]
    text = dom.stdout.decode("utf-8", errors="replace")
    for p in report["parts"]:
        assert f'id="{p["name"]}"' in text, p["name"]
    # Every picture report.json names is inlined: each part's PNGs (surface, deviation, types, and a
    # frame plot or coverage map where it has one) and the SVG of each flat pattern.
    pngs = sum(len(p.get("pictures") or {}) for p in report["parts"])
    svgs = sum(len((p.get("flat") or {}).get("patterns") or []) for p in report["parts"])
    assert pngs >= 3 * len(report["parts"])
    assert text.count('src="data:image/png;base64,') == pngs
    assert text.count('src="data:image/svg+xml;base64,') == svgs
    assert text.count("<img ") == pngs + svgs


def test_step_conversions_are_reported(gallery):
    """A revolved conic is written in its exact rational form; report.json says so, with the deviation."""
    _, report = gallery
    by_name = {p["name"]: p for p in report["parts"]}
    notes = by_name["eq6_03_ellipsoid"]["exports"]["step"]["notes"]
    assert any("rational" in n.lower() for n in notes), notes
    assert by_name["eq6_03_ellipsoid"]["exports"]["step"]["verified"] is True
