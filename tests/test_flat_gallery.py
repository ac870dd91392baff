"""The gallery's flat stage (app/flat_stage.py): patterns beside the STEP, in report.json and report.html.

Closed forms by hand. Fig. 6-2's cone (radii r1 = 1, r2 = 3, length 5) has the slant
s = sqrt(2^2 + 5^2) = sqrt(29); the apex lies s r1 / (r2 - r1) = sqrt(29)/2 before the small rim
along the slant, so the annular sector has the radii R1 = sqrt(29)/2 and R2 = 3 sqrt(29)/2 and the
angle 2 pi r1 / R1 = 4 pi / sqrt(29); area (angle / 2)(R2^2 - R1^2) = (2 pi / sqrt 29)(2 x 29)
= 4 pi sqrt(29) (= pi (r1 + r2) s, the cone's), perimeter angle (R1 + R2) + 2 (R2 - R1)
= 8 pi + 2 sqrt(29) (the two arcs and the seam twice).

The hopper (examples/flat_frustum_hopper.py: inside radii 75 and 300, 300 high, 3 mm plate,
K-factor 0.44) is developed on its neutral surface k t = 1.32 mm out along the normal
[cos a, -sin a] (sin a = 225/375 = 0.6, cos a = 0.8): the slant radii 125 and 500 of the inside
grow by k t cot a = 1.32 x 4/3 = 1.76, the angle stays 2 pi sin a = 1.2 pi, so the area is
0.6 pi (501.76^2 - 126.76^2) and the arcs 1.2 pi x 126.76 and 1.2 pi x 501.76.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import ezdxf
import pytest

from parasurf.app import pipeline

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

CONE_R1, CONE_R2 = math.sqrt(29) / 2, 3 * math.sqrt(29) / 2
CONE_ANGLE = 4 * math.pi / math.sqrt(29)
HOPPER_R1, HOPPER_R2 = 125.0 + 1.76, 500.0 + 1.76
HOPPER_ANGLE = 1.2 * math.pi


def _sector_area(r1: float, r2: float, angle: float) -> float:
    return 0.5 * angle * (r2 ** 2 - r1 ** 2)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("flat_gallery")
    scripts = [EXAMPLES / "fig6_02_cone.py", EXAMPLES / "flat_frustum_hopper.py", EXAMPLES / "fig6_06_sphere.py"]
    result = pipeline.run(scripts, out, formats=("step",), progress=False, samples=(12, 12), command="gallery")
    return out, {p["name"]: p for p in json.loads((out / "report.json").read_text())["parts"]}, result


def _cut_arcs(path: Path) -> list:
    doc = ezdxf.readfile(path)
    return [e for e in doc.modelspace().query("ARC") if e.dxf.layer == "CUT"]


@pytest.mark.parametrize("name, r1, r2, angle, thickness", [
    ("fig6_02_cone", CONE_R1, CONE_R2, CONE_ANGLE, 0.0),
    ("flat_frustum_hopper", HOPPER_R1, HOPPER_R2, HOPPER_ANGLE, 3.0),
])
def test_developable_part_has_its_pattern_beside_the_step(report, name, r1, r2, angle, thickness):
    out, parts, _ = report
    p = parts[name]
    assert p["status"] == "passed"
    found = p["flat"]
    assert found["status"] == "developed" and found["kfactor"] == 0.44 and found["thickness"] == thickness
    assert found["files"] == [f"{name}.flat.dxf", f"{name}.flat.svg"]
    assert (out / f"{name}.step").exists() and (out / f"{name}.flat.svg").exists()
    (pattern,) = found["patterns"]
    expected = _sector_area(r1, r2, angle)
    assert pattern["area"] == pytest.approx(expected, rel=1e-9)
    assert pattern["perimeter"] == pytest.approx(angle * (r1 + r2) + 2 * (r2 - r1), rel=1e-9)
    for key in ("boundary_error", "perimeter_error", "ruling_error", "area_error", "metric_error"):
        assert pattern[key] <= 1e-9, key
    assert pattern["proof_passed"] and pattern["dxf_passed"]
    # the file itself, read by ezdxf: two exact arcs of the sector's radii and angle give its area
    arcs = sorted(_cut_arcs(out / pattern["dxf"]), key=lambda e: e.dxf.radius)
    assert len(arcs) == 2
    for arc, radius in zip(arcs, (r1, r2)):
        assert arc.dxf.radius == pytest.approx(radius, rel=1e-9)
        sweep = math.radians((arc.dxf.end_angle - arc.dxf.start_angle) % 360.0)
        assert sweep == pytest.approx(angle, rel=1e-9)
    area_from_file = _sector_area(arcs[0].dxf.radius, arcs[1].dxf.radius,
                                  math.radians((arcs[1].dxf.end_angle - arcs[1].dxf.start_angle) % 360.0))
    assert area_from_file == pytest.approx(expected, rel=1e-9)
    assert p["timings"]["flat"] >= 0.0


def test_cone_area_is_the_cone_surface_area(report):
    _, parts, _ = report
    assert parts["fig6_02_cone"]["flat"]["patterns"][0]["area"] == pytest.approx(4 * math.pi * math.sqrt(29),
                                                                                 rel=1e-9)


def test_sphere_is_not_developable_and_has_no_pattern(report):
    out, parts, _ = report
    p = parts["eq6_02_sphere"]
    assert p["flat"] is None
    assert "flat" in p["timings"]
    assert not list(out.glob("eq6_02_sphere.flat.*"))


def test_report_html_embeds_the_pattern_pictures(report):
    out, _, _ = report
    page = (out / "report.html").read_text()
    # fig6_02_cone.py holds two cones (fig6_02_cone, ex6_01_cone), then the hopper; the sphere has none
    assert page.count("data:image/svg+xml;base64,") == 3
    assert "Flat pattern" in page and "flat_frustum_hopper.flat.dxf" in page


def test_no_scratch_folder_is_left(report):
    out, _, _ = report
    assert not list(out.glob(".flat-*"))


def test_check_without_output_folder_writes_no_pattern(tmp_path):
    (part,) = pipeline.load_parts(EXAMPLES / "flat_frustum_hopper.py")
    record = pipeline.process_part(part, None, samples=(8, 8))
    assert record.flat is None and "flat" not in record.timings


def test_a_part_without_pattern_leaves_no_earlier_pattern(tmp_path):
    (sphere,) = pipeline.load_parts(EXAMPLES / "fig6_06_sphere.py")
    for suffix in ("dxf", "svg"):
        (tmp_path / f"eq6_02_sphere.flat.{suffix}").write_text("an earlier run's")
    record = pipeline.process_part(sphere, tmp_path, formats=("step",), pictures=False, samples=(8, 8))
    assert record.flat is None
    assert not list(tmp_path.glob("eq6_02_sphere.flat.*"))


def test_transition_is_in_the_gallery_with_its_pattern_and_step(tmp_path):
    """examples/flat_transition.py (A 200, B 150, r 100, h 250) in a gallery run: it passes, its STEP
    reads back, and its one connected pattern has the area and perimeter of the closed forms --
    two triangles of base 2A and height sqrt((B - r)^2 + h^2), two of base 2B and height
    sqrt((A - r)^2 + h^2), four cone pieces (r / 2) int_0^(pi/2) sqrt(h^2 + (r - A cos p - B sin p)^2) dp
    (by scipy here), and the perimeter 2 (2A + 2B) + 2 pi r + 2 sqrt((B - r)^2 + h^2)."""
    from scipy.integrate import quad

    a, b, r, h = 200.0, 150.0, 100.0, 250.0
    cone = 0.5 * r * quad(lambda p: math.sqrt(h * h + (r - a * math.cos(p) - b * math.sin(p)) ** 2), 0.0,
                          math.pi / 2, epsabs=0.0, epsrel=1e-13)[0]
    area = 2 * a * math.hypot(b - r, h) + 2 * b * math.hypot(a - r, h) + 4 * cone
    perimeter = 2 * (2 * a + 2 * b) + 2 * math.pi * r + 2 * math.hypot(b - r, h)
    pipeline.run([EXAMPLES / "flat_transition.py"], tmp_path, formats=("step",), progress=False, samples=(12, 12),
                 command="gallery")
    (p,) = json.loads((tmp_path / "report.json").read_text())["parts"]
    assert p["status"] == "passed", p["problems"]
    assert p["area_brep"] == pytest.approx(area, rel=1e-9)
    step = p["exports"]["step"]["items"][0]
    assert step["reimport"]["area"] <= 1e-9 and step["formula"]["file_area"] <= 1e-9
    (pattern,) = p["flat"]["patterns"]
    assert pattern["area"] == pytest.approx(area, rel=1e-9)
    assert pattern["perimeter"] == pytest.approx(perimeter, rel=1e-9)
    assert pattern["proof_passed"] and pattern["dxf_passed"]
    assert (tmp_path / "flat_transition.flat.dxf").exists() and (tmp_path / "flat_transition.step").exists()
