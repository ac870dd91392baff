"""``parasurf flat``: part scripts -> DXF + SVG + flat.json, exit status 0 / 1 / 2.

The DXF files are read back here with ezdxf and compared with the hand-derived figures of the
examples' docstrings (the hopper's sector, the neutral surface of the 3 mm plate, the
transition's seam); non-developable parts are skipped with max |K| in the reason.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import ezdxf
import pytest

from parasurf.app.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _arcs(path):
    doc = ezdxf.readfile(str(path))
    return sorted((e.dxf.radius, (e.dxf.end_angle - e.dxf.start_angle) % 360)
                  for e in doc.modelspace().query("ARC[layer=='CUT']"))


@pytest.fixture(scope="module")
def hopper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("flat")
    code = main(["flat", str(EXAMPLES / "flat_frustum_hopper.py"), str(EXAMPLES / "fig6_06_sphere.py"),
                 "-o", str(out), "--material", "S235JR mild steel"])
    return code, out, json.loads((out / "flat.json").read_text())


def test_hopper_uses_the_parts_thickness_and_the_default_kfactor(hopper_run):
    code, out, report = hopper_run
    assert code == 0
    # the folder's lock file stays, as after build (app/outdir.py: removing it would let a third run in)
    assert {p.name for p in out.iterdir()} == {".parasurf.lock", "flat.json", "flat_frustum_hopper.dxf",
                                               "flat_frustum_hopper.svg"}
    # 3 mm plate (the part's thickness), K = 0.44: slant radii 125 + 1.76 and 500 + 1.76, 216 degrees
    arcs = _arcs(out / "flat_frustum_hopper.dxf")
    assert [r for r, _ in arcs] == pytest.approx([126.76, 501.76], rel=1e-12)
    assert all(sweep == pytest.approx(216.0, rel=1e-12) for _, sweep in arcs)
    hopper = report["parts"][0]
    assert hopper["status"] == "developed"
    pat = hopper["patterns"][0]
    assert pat["thickness"] == 3.0 and pat["kfactor"] == 0.44 and pat["kind"] == "annular sector"
    assert pat["area"] == pytest.approx(141417.0 * math.pi, rel=1e-12)
    assert pat["proof"]["passed"] and pat["dxf_check"]["closed"] and pat["dxf_check"]["cut_entities"] == {
        "LINE": 2, "ARC": 2}
    texts = [e.dxf.text for e in ezdxf.readfile(str(out / "flat_frustum_hopper.dxf")).modelspace().query("TEXT")]
    assert "flat_frustum_hopper" in texts and any("S235JR mild steel" in t for t in texts)


def test_sphere_is_listed_as_not_developable(hopper_run):
    _, _, report = hopper_run
    sphere = report["parts"][1]
    assert sphere["status"] == "not developable" and sphere["patterns"] == []
    assert "max |K| = 0.25" in sphere["reason"] and sphere["developability"]["max_abs_K"] == pytest.approx(0.25)
    assert report["summary"] == {"total": 2, "developed": 1, "skipped": 1, "failed": 0, "patterns": 1, "ok": True}


def test_thickness_and_kfactor_options(tmp_path, capsys):
    code = main(["flat", str(EXAMPLES / "flat_frustum_hopper.py"), "-o", str(tmp_path), "--thickness", "0",
                 "--json"])
    assert code == 0
    report = json.loads(capsys.readouterr().out)   # stdout holds the report alone
    assert report["parts"][0]["patterns"][0]["thickness"] == 0.0
    assert [r for r, _ in _arcs(tmp_path / "flat_frustum_hopper.dxf")] == pytest.approx([125.0, 500.0], rel=1e-12)
    code = main(["flat", str(EXAMPLES / "flat_frustum_hopper.py"), "-o", str(tmp_path), "--kfactor", "0.5"])
    assert code == 0
    # k t cot a = 0.5 x 3 x 4/3 = 2
    assert [r for r, _ in _arcs(tmp_path / "flat_frustum_hopper.dxf")] == pytest.approx([127.0, 502.0], rel=1e-12)


def test_transition_with_the_seam_where_the_user_says(tmp_path):
    A, B, R, H = 200.0, 150.0, 100.0, 250.0
    code = main(["flat", str(EXAMPLES / "flat_transition.py"), "-o", str(tmp_path), "--seam", str(2.5 / 9)])
    assert code == 0
    pat = json.loads((tmp_path / "flat.json").read_text())["parts"][0]["patterns"][0]
    assert pat["seam"] == pytest.approx(2.5 / 9)
    assert pat["perimeter"] == pytest.approx(2 * (2 * A + 2 * B) + 2 * math.pi * R + 2 * math.hypot(A - R, H),
                                             rel=1e-12)
    # from the seam: the half triangle, cone, triangle, cone, triangle, cone, the last span, the wrap
    # to the first span (the seam of the parameter, not of the pattern), cone, the other half
    assert [p["kind"] for p in pat["pieces"]] == ["planar", "conical"] * 3 + ["planar", "planar", "conical",
                                                                           "planar"]
    assert pat["dxf_check"]["cut_entities"]["LWPOLYLINE"] == 4


def test_only_non_developable_parts_exit_1(tmp_path, capsys):
    code = main(["flat", str(EXAMPLES / "fig6_26_bilinear.py"), "-o", str(tmp_path)])
    assert code == 1
    out = capsys.readouterr().out
    assert "not developable" in out and "max |K|" in out


@pytest.mark.parametrize("argv", [["flat", "missing.py"], ["flat", "x.py", "--kfactor", "1.5"],
                                  ["flat", "x.py", "--thickness", "-1"]])
def test_user_and_usage_errors_exit_2(argv, tmp_path, capsys):
    assert main(argv + ["-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_a_folder_another_run_holds_is_refused_and_left_alone(tmp_path, capsys, monkeypatch):
    """parasurf flat takes the output folder's lock as build does: a busy folder gets one line, exit 2."""
    from parasurf.app.outdir import claimed

    monkeypatch.setenv("PARASURF_LOCK_WAIT", "0")
    with claimed(tmp_path):
        assert main(["flat", str(EXAMPLES / "flat_frustum_hopper.py"), "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "the output folder is in use by another parasurf run" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == [".parasurf.lock"]


def test_names_differing_only_in_case_are_refused(tmp_path, capsys):
    script = tmp_path / "two.py"
    script.write_text("import parasurf as ps\n"
                      "PARTS = [ps.Part(name='Hop', surface=ps.Cone(1.0, 2.0, 3.0)),\n"
                      "         ps.Part(name='hop', surface=ps.Cone(1.0, 2.0, 4.0))]\n")
    assert main(["flat", str(script), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "Hop" in err and "hop" in err and not (tmp_path / "out" / "flat.json").exists()
