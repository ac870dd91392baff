"""parasurf.app.report_json, report_html and pictures: the JSON schema, the summary, the self-contained HTML page.

Records are written by hand here (not produced by the pipeline), so the summary's counts,
worst deviation and slowest part are checked against values chosen in the test.
"""
from __future__ import annotations

import io
import json
import re

import numpy as np
import pytest

from parasurf.app import pictures, report_html, report_json


def _png(path, colour="#2e86ab"):
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (pictures.WIDTH, pictures.HEIGHT), colour).save(buf, format="PNG")
    path.write_bytes(buf.getvalue())
    return path


def _record(tmp_path, name, status, distance, seconds, *, reason="", size=4.0, flag=None, unexpected=False):
    step = tmp_path / f"{name}.step"
    step.write_bytes(b"x" * 100)
    pics = {k: str(_png(tmp_path / f"{name}-{k}.png")) for k in ("surface", "deviation", "types")}
    return {
        "name": name, "script": f"/somewhere/{name}.py", "description": f"<b>{name}</b> & co",
        "equations": ["6-2"], "surface": "Sphere", "param_names": ["t", "phi"], "domain": [[0, 1], [0, 2]],
        "status": status, "reason": reason, "problems": [reason] if reason else [], "flag": flag,
        "unexpected_pass": unexpected,
        "book": [{"label": "Q(0.5, pi/3)", "params": [0.5, 1.0472], "book": [1.5625, 1.031, 1.786],
                  "expected": [3.0625, 1.03125, 1.7862], "computed": [3.0625, 1.03125, 1.78620],
                  "erratum": "x printed 1.5625", "error": 0.0, "tolerance": 5e-5, "agrees": True}],
        "kind": "revolution", "exact": True, "tolerance": 1e-7, "notes": [], "samples": [16, 16],
        "max_distance": distance, "rms_distance": distance, "max_normal_angle": 0.0, "max_curvature_error": 0.0,
        "area_analytic": 10.0, "area_brep": 10.0, "volume_analytic": 5.0, "volume_brep": 5.0, "size": size,
        "distance_bound": 4e-9,
        "valid": True, "passed": status == "passed", "check_reasons": [], "surface_types": {"elliptic": 1.0},
        "unit": "mm", "step_unit": "mm", "files": {"step": str(step)}, "exports": {}, "step": str(step),
        "pictures": pics, "timings": {"build": seconds / 2, "total": seconds},
    }


@pytest.fixture
def records(tmp_path):
    return [
        _record(tmp_path, "alpha", "passed", 1e-12, 0.5),
        _record(tmp_path, "beta", "failed", 3e-4, 2.5, reason="max distance 3e-4 > 1e-9", size=2.0),
        _record(tmp_path, "gamma", "flagged", 1e-2, 1.0, reason="self-intersects", flag="self-intersects"),
        _record(tmp_path, "delta", "passed", None, 0.1, reason="flagged (x) but passed", flag="x", unexpected=True),
    ]


def test_summary_counts_worst_slowest(tmp_path, records):
    rep = report_json.build_report(records, outdir=tmp_path, command="gallery", formats=("step",))
    s = rep["summary"]
    assert (s["total"], s["passed"], s["flagged"], s["failed"], s["unexpected_passes"]) == (4, 2, 1, 1, 1)
    assert s["ok"] is False
    assert s["worst_deviation"] == {"name": "gamma", "max_distance": 1e-2, "relative": 1e-2 / 4.0}
    assert s["slowest"] == {"name": "beta", "seconds": 2.5}
    # Four STEP files of 100 bytes and twelve pictures.
    picture_bytes = sum((tmp_path / f"{n}-{k}.png").stat().st_size
                   for n in ("alpha", "beta", "gamma", "delta") for k in ("surface", "deviation", "types"))
    assert s["output_bytes"] == 400 + picture_bytes


def test_paths_relative_to_the_report(tmp_path, records):
    sub = tmp_path / "report-here"
    sub.mkdir()
    rep = report_json.build_report(records, outdir=sub)
    p = rep["parts"][0]
    assert p["step"] == "../alpha.step" and p["files"] == {"step": "../alpha.step"}
    assert p["pictures"]["surface"] == "../alpha-surface.png"


def test_json_schema_and_strictness(tmp_path, records):
    rep = report_json.build_report(records, outdir=tmp_path)
    path = report_json.write_json(rep, tmp_path / "report.json")
    data = json.loads(path.read_text())
    assert data["schema"] == report_json.SCHEMA_VERSION and isinstance(data["parts"], list)
    for p in data["parts"]:
        assert set(report_json.PART_FIELDS) <= set(p)
        for b in p["book"]:
            assert set(b) >= {"label", "params", "book", "expected", "computed", "erratum"}
    assert set(data["summary"]) >= {"total", "passed", "flagged", "failed", "worst_deviation", "slowest",
                                    "output_bytes", "elapsed", "versions", "ok"}
    records[0]["max_distance"] = float("nan")
    with pytest.raises(ValueError):
        report_json.to_json(report_json.build_report(records, outdir=tmp_path))
    assert not list(tmp_path.glob(".report.json*"))  # no temporary left behind


def test_html_is_self_contained_and_escaped(tmp_path, records):
    rep = report_json.build_report(records, outdir=tmp_path, command="gallery")
    page = report_html.write_html(rep, tmp_path / "report.html", pictures_root=tmp_path).read_text()
    for name in ("alpha", "beta", "gamma", "delta"):
        assert f'id="{name}"' in page
    imgs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert len(imgs) == 12 and all(src.startswith("data:image/png;base64,") for src in imgs)
    # No external resource: nothing fetched over the network, no scripts.
    assert not re.search(r'(src|href)="(https?:)?//', page)
    assert "<script" not in page.lower() and "@import" not in page
    # User text is escaped.
    assert "<b>alpha</b>" not in page and "&lt;b&gt;alpha&lt;/b&gt; &amp; co" in page
    assert page.count('<td><span class="badge failed">failed</span></td>') == 1  # index row
    assert page.count('<span class="badge failed">failed</span></h2>') == 1  # section heading
    assert page.count('<span class="badge flagged">flagged</span></h2>') == 1
    assert "x printed 1.5625" in page and "self-intersects" in page
    assert 'href="beta.step"' in page


def test_png_helpers_and_sizes():
    t, p = np.linspace(0, np.pi, 12), np.linspace(0, 2 * np.pi, 16)
    tt, pp = np.meshgrid(t, p, indexing="ij")
    pts = np.stack([np.cos(tt), np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp)], axis=-1)
    for data in (pictures.render_surface(pts, pts, (0.2, 0.4, 0.8)),
                 pictures.render_deviation(t, p, np.full((12, 16), 1e-9), param_names=("t", "phi"), bound=1e-8),
                 pictures.render_types(t, p, np.full((12, 16), "planar")),
                 pictures.render_message("nothing")):
        assert pictures.png_size(data) == (320, 240)
    with pytest.raises(ValueError, match="PNG"):
        pictures.png_size(b"GIF89a" + b"\0" * 30)


def test_surface_view_is_a_disc_for_a_sphere_and_shows_its_near_side():
    # A unit sphere seen from anywhere is a disc; the view fits its extent into 0.9 of the 240 pixel
    # height, so the disc's radius is 108 px and its area pi 108^2. The near hemisphere (towards the
    # eye at elevation 24, azimuth -58 degrees) gets one normal and the far one another, so the centre
    # pixel tells which was drawn in front.
    t, p = np.linspace(0, np.pi, 60), np.linspace(0, 2 * np.pi, 90)
    tt, pp = np.meshgrid(t, p, indexing="ij")
    pts = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), np.cos(tt)], axis=-1)
    e, a = np.radians(24.0), np.radians(-58.0)
    eye = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    near = (pts @ eye) > 0
    normals = np.where(near[..., None], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    px = _colours(pictures.render_surface(pts, normals, (1.0, 0.0, 0.0))).reshape(240, 320, 3)
    drawn = np.any(px != 255, axis=-1)
    assert abs(drawn.sum() / (np.pi * 108 ** 2) - 1) < 0.03
    light = np.array([-0.45, -0.55, 0.70]) / np.linalg.norm([-0.45, -0.55, 0.70])
    lam = abs(light[2])                                     # the near side's normal is +z
    assert abs(px[120, 160, 0] - round(255 * min(1.0, 0.35 + 0.65 * lam + 0.08 * lam ** 8))) <= 1
    assert not np.any(drawn[:5]) and not np.any(drawn[-5:])  # margins stay white


def test_picture_argument_checks():
    with pytest.raises(ValueError, match=r"points: expected an \(n, m, 3\) grid"):
        pictures.render_surface(np.zeros((4, 3)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="normals: expected shape"):
        pictures.render_surface(np.zeros((4, 4, 3)), np.zeros((4, 3, 3)))
    with pytest.raises(ValueError, match=r"distances: expected shape \(len\(us\), len\(vs\)\) = \(3, 4\)"):
        pictures.render_deviation(np.arange(3.0), np.arange(4.0), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="types: expected shape"):
        pictures.render_types(np.arange(3.0), np.arange(4.0), np.full((3, 3), "planar"))


def _colours(data: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(data), format="png")[..., :3]
    return np.round(img.reshape(-1, 3) * 255).astype(int)


def _has(pixels: np.ndarray, hex_colour: str, min_count: int) -> bool:
    rgb = np.array([int(hex_colour[i:i + 2], 16) for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(pixels - rgb) <= 2, axis=1))) >= min_count


def test_type_map_draws_each_class_in_its_colour():
    # Left half hyperbolic, right half parabolic: both colours fill large areas, the
    # elliptic and planar colours appear only as small legend swatches.
    u, v = np.linspace(0, 1, 10), np.linspace(0, 1, 10)
    types = np.where(np.arange(10)[:, None] < 5, "hyperbolic", "parabolic").repeat(1, axis=1)
    types = np.broadcast_to(types, (10, 10))
    px = _colours(pictures.render_types(u, v, types))
    elliptic, hyperbolic, parabolic, planar = pictures.TYPE_COLOURS
    assert _has(px, hyperbolic, 3000) and _has(px, parabolic, 3000)
    assert not _has(px, elliptic, 1000) and not _has(px, planar, 1000)
    assert _has(px, elliptic, 20) and _has(px, planar, 20)  # legend entries are always shown


def test_writers_make_a_missing_folder_or_name_the_path(tmp_path, records):
    # issue 8: the folder is made when its parent exists; deeper is a ValueError naming the path
    rep = report_json.build_report(records, outdir=tmp_path)
    report_json.write_json(rep, tmp_path / "new" / "report.json")
    report_html.write_html(rep, tmp_path / "other" / "report.html", pictures_root=tmp_path)
    assert json.loads((tmp_path / "new" / "report.json").read_text())["summary"]["total"] == 4
    assert (tmp_path / "other" / "report.html").read_text().startswith("<!DOCTYPE html>")
    with pytest.raises(ValueError, match=r"missing.*and so is its parent"):
        report_json.write_json(rep, tmp_path / "a" / "b" / "report.json")
    assert not (tmp_path / "a").exists()


def test_page_says_what_the_area_and_volume_are_measured_against(tmp_path, records):
    records[0]["measures"] = {"scope": "solid", "analytic_method": "steiner"}
    records[1]["measures"] = {"scope": "carrying faces", "analytic_method": "surface"}
    page = report_html.render_html(report_json.build_report(records, outdir=tmp_path), pictures_root=tmp_path)
    assert "the solid&#x27;s formulas (steiner), against all faces and solids" in page
    assert "the analytic surface, against the faces carrying it" in page
