"""Every bundled part script in examples/ loads, and its printed values hold.

For each ``examples/*.py`` the script is run with :func:`runpy.run_path` and its
``PARTS`` (or ``parts()``) is checked:

- a non-empty list of :class:`parasurf.Part`, names unique across all examples;
- every equation a part claims is cited in the script's module docstring;
- every :class:`parasurf.BookValue`: the computed point equals ``expected`` (which the
  script derives by hand, never through parasurf) to 1e-12; where ``erratum`` is empty the
  printed ``book`` value agrees with ``expected`` to the precision it is printed to; where
  ``erratum`` is given, ``book`` really differs from ``expected``;
- the script's optional ``CHECKS``: hand-derived points ``{"part", "params", "point"}``,
  implicit equations ``{"part", "implicit"}`` (a function of points returning a dimensionless
  residual that is zero on the surface), and Pappus/closed-form volumes ``{"part", "volume"}``;
- revolved parts meant to be solids really close: the profile is a closed curve or both of
  its ends lie on the axis; swept solids sweep a closed profile.

The B-rep path (build, cross-check, STEP) of every example is the gallery test's job.
"""
from __future__ import annotations

import re
import runpy
from pathlib import Path

import numpy as np
import pytest

import parasurf as ps

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(p for p in EXAMPLES.glob("*.py") if not p.name.startswith("_"))

#: A numerically exact evaluation of a closed form: float64 rounding only.
EXACT = 1e-12


def _load(path: Path) -> dict:
    return runpy.run_path(str(path), run_name=f"parasurf_example_{path.stem}")


def _parts(ns: dict) -> list:
    if "PARTS" in ns:
        return ns["PARTS"]
    if "parts" in ns and callable(ns["parts"]):
        return ns["parts"]()
    raise AssertionError("script defines neither PARTS nor parts()")


@pytest.fixture(scope="module")
def loaded() -> dict:
    return {p.stem: _load(p) for p in SCRIPTS}


def _decimals(x: float) -> int:
    """Decimals a printed number carries, read from its shortest repr (1.3 -> 1, 9.388 -> 3)."""
    text = repr(float(x))
    if "e" in text or "E" in text:
        mantissa, exp = text.lower().split("e")
        frac = mantissa.split(".")[1] if "." in mantissa else ""
        frac = "" if frac == "0" else frac
        return max(0, len(frac) - int(exp))
    frac = text.split(".")[1]
    return 0 if frac == "0" else len(frac)


def _printed_tolerance(x: float) -> float:
    """Half a unit in the last printed place; integers in the worked examples are exact."""
    d = _decimals(x)
    return 1e-9 if d == 0 else 0.5 * 10.0 ** (-d) + 1e-12


def test_examples_exist():
    assert len(SCRIPTS) >= 20, [p.name for p in SCRIPTS]
    assert (EXAMPLES / "README.md").is_file()


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_script_parts(path):
    ns = _load(path)
    parts = _parts(ns)
    assert isinstance(parts, list) and parts, "PARTS must be a non-empty list"
    doc = ns.get("__doc__") or ""
    assert doc.strip(), "the script needs a module docstring citing what it implements"
    for part in parts:
        assert isinstance(part, ps.Part), type(part)
        assert part.description.strip(), f"{part.name}: empty description"
        assert part.equations, f"{part.name}: cites no equation"
        for eq in part.equations:
            # "6-1" must be cited as itself, not found inside "6-10"
            cited = re.search(rf"(?<![\w-]){re.escape(eq)}(?![\w-])", doc)
            assert cited, f"{part.name}: equation {eq!r} is not cited in the module docstring"
        if part.flag is not None:
            assert part.flag.strip(), f"{part.name}: empty flag reason"
    # scripts never reach into the kernel side
    source = path.read_text()
    for banned in ("build123d", "OCP", "cadquery"):
        assert f"import {banned}" not in source and f"from {banned}" not in source, banned


def test_names_unique_across_examples(loaded):
    seen = {}
    for stem, ns in loaded.items():
        for part in _parts(ns):
            assert part.name not in seen, f"{part.name} in both {seen.get(part.name)} and {stem}"
            seen[part.name] = stem


def _book_cases():
    cases = []
    for path in SCRIPTS:
        for part in _parts(_load(path)):
            for i, bv in enumerate(part.book):
                cases.append(pytest.param(path, part.name, i, id=f"{part.name}-{bv.label}"))
    return cases


def _part(path, name):
    return next(p for p in _parts(_load(path)) if p.name == name)


@pytest.mark.parametrize("path,name,i", _book_cases())
def test_book_values(path, name, i):
    part = _part(path, name)
    bv = part.book[i]
    expected = np.asarray(bv.expected, dtype=float)
    book = np.asarray(bv.book, dtype=float)
    computed = np.asarray(bv.computed(part.surface))
    assert computed.shape == expected.shape == book.shape == (3,)
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(computed, expected, rtol=0, atol=EXACT * scale,
                               err_msg=f"{name} {bv.label}: computed vs hand-derived")
    tol = np.array([_printed_tolerance(b) for b in bv.book])
    agrees = np.abs(book - expected) <= tol
    if bv.erratum:
        assert not agrees.all(), f"{name} {bv.label}: erratum recorded but the printed value is right"
    else:
        assert agrees.all(), (f"{name} {bv.label}: printed {bv.book} vs correct {bv.expected} "
                              f"(tolerance {tol}) with no erratum recorded")


def test_decimals_reader():
    assert _decimals(1.3) == 1 and _decimals(9.388) == 3 and _decimals(5.0) == 0
    assert _decimals(1.3125) == 4 and _decimals(0.75) == 2


def _check_cases():
    cases = []
    for path in SCRIPTS:
        for j, chk in enumerate(_load(path).get("CHECKS", [])):
            kind = next(k for k in ("params", "implicit", "volume") if k in chk)
            cases.append(pytest.param(path, j, id=f"{chk['part']}-{kind}-{j}"))
    return cases


def _sample_grid(surface, n=9):
    (u0, u1), (v0, v1) = surface.domain
    return surface.grid(np.linspace(u0, u1, n), np.linspace(v0, v1, n))


@pytest.mark.parametrize("path,j", _check_cases())
def test_checks(path, j):
    chk = _load(path)["CHECKS"][j]
    part = _part(path, chk["part"])
    s = part.surface
    if "params" in chk:
        got = s.evaluate(*chk["params"])
        want = np.asarray(chk["point"], dtype=float)
        scale = max(1.0, float(np.max(np.abs(want))))
        np.testing.assert_allclose(got, want, rtol=0, atol=EXACT * scale,
                                   err_msg=f"{part.name} at {chk['params']}: {chk.get('what', '')}")
    elif "implicit" in chk:
        residual = np.asarray(chk["implicit"](_sample_grid(s)))
        assert np.all(np.isfinite(residual))
        assert np.max(np.abs(residual)) < 1e-11, f"{part.name}: {chk.get('what', '')}"
    else:
        vol = getattr(ps, "volume", None)
        if vol is None:
            pytest.skip("parasurf.volume not available")
        got = vol(s)
        assert got is not None
        assert abs(abs(got) - chk["volume"]) <= 1e-9 * chk["volume"], (got, chk["volume"])


def _revolution_parts():
    out = []
    for path in SCRIPTS:
        for part in _parts(_load(path)):
            if part.solid is True and part.thickness is None:
                out.append(pytest.param(path, part.name, id=part.name))
    return out


@pytest.mark.parametrize("path,name", _revolution_parts())
def test_solids_close(path, name):
    """A part insisted on as a solid must enclose a volume: its generator closes."""
    part = _part(path, name)
    s = part.surface
    revolution = getattr(ps, "Revolution", None)
    sweep = getattr(ps, "Sweep", None)
    path_sweep = getattr(ps, "PathSweep", None)
    if revolution is not None and isinstance(s, revolution):
        prof = s.profile
        t0, t1 = prof.domain
        ends = prof.evaluate(np.array([t0, t1]))
        size = float(np.ptp(prof.evaluate(np.linspace(t0, t1, 65)), axis=0).max())
        if np.linalg.norm(ends[0] - ends[1]) <= EXACT * size:
            return  # any angle: a partial turn is capped with its planar meridian sections (issue 8)
        a = np.asarray(s.axis_point, dtype=float)
        d = np.asarray(s.axis_direction, dtype=float)
        off = (ends - a) - np.outer((ends - a) @ d, d)
        assert np.all(np.linalg.norm(off, axis=1) <= EXACT * size), \
            f"{name}: profile neither closes nor ends on the axis ({ends.tolist()})"  # any angle (issue 8)
    elif (sweep is not None and isinstance(s, sweep)) or (path_sweep is not None and isinstance(s, path_sweep)):
        prof = s.profile
        t0, t1 = prof.domain
        ends = prof.evaluate(np.array([t0, t1]))
        assert np.allclose(ends[0], ends[1], rtol=0, atol=EXACT), f"{name}: swept profile is not closed"
    else:
        # Closed patches (e.g. a B-spline net wrapped on itself) must at least repeat their seam.
        (u0, u1), (v0, v1) = s.domain
        vs = np.linspace(v0, v1, 17)
        us = np.linspace(u0, u1, 17)
        seam_u = np.allclose(s.grid([u0], vs), s.grid([u1], vs), atol=1e-9)
        seam_v = np.allclose(s.grid(us, [v0]), s.grid(us, [v1]), atol=1e-9)
        assert seam_u or seam_v, f"{name}: solid=True but the surface has no closed direction"


def _developable_cases():
    out = []
    for path in SCRIPTS:
        for name, flag in _load(path).get("DEVELOPABLE", {}).items():
            out.append(pytest.param(path, name, flag, id=name))
    return out


@pytest.mark.parametrize("path,name,flag", _developable_cases())
def test_developable_claims(path, name, flag):
    """A script's claim that a part is (or is not) developable, Eq. 6-48 through parasurf."""
    part = _part(path, name)
    assert ps.is_developable(part.surface) is flag


#: Every worked example and figure the gallery must show, and the real parts.
REQUIRED = {
    "fig6_01_cylinder", "fig6_02_cone", "ex6_01_cone", "fig6_03_disc", "fig6_03_disc_hole",
    "fig6_04_cone_with_hole", "eq6_02_sphere", "eq6_03_ellipsoid", "fig6_07_torus_circular",
    "fig6_07_torus_elliptical", "eq6_05_paraboloid", "eq6_06_hyperboloid", "sec6_02_hyperboloid_one_sheet",
    "ex6_02_parabolic_blend", "fig6_10_mug", "ex6_03_arbitrary_axis", "ex6_04_helical_sweep",
    "ex6_05_cubic_spline_sweep", "ex6_06_square_sweep", "fig6_26_bilinear", "sec6_08_ruled",
    "ex6_11_elliptic_cone", "sec6_09_linear_coons", "sec6_10_bicubic_coons", "patch_bezier_pillow",
    "patch_bspline_panel", "patch_nurbs_quarter_cylinder",
    "part_bottle", "part_fan_blade", "part_hull_section",
}


def test_required_examples_present(loaded):
    names = {p.name for ns in loaded.values() for p in _parts(ns)}
    assert REQUIRED <= names, sorted(REQUIRED - names)


def test_flags_and_book_values_where_the_text_prints_them(loaded):
    parts = {p.name: p for ns in loaded.values() for p in _parts(ns)}
    # the text itself says Ex. 6-3's surface self-intersects
    assert parts["ex6_03_arbitrary_axis"].flag
    assert all(parts[n].flag is None for n in REQUIRED - {"ex6_03_arbitrary_axis"})
    # every worked example that prints a point carries it
    for name in ("ex6_01_cone", "ex6_02_parabolic_blend", "ex6_03_arbitrary_axis", "ex6_04_helical_sweep",
                 "ex6_05_cubic_spline_sweep", "sec6_08_ruled"):
        assert parts[name].book, name
    # the one erratum of a final printed value the assignment names: Ex. 6-5
    (bv,) = parts["ex6_05_cubic_spline_sweep"].book
    assert bv.book == (3.0, 1.5, 5.0) and bv.expected == (1.5, 1.5, 5.0) and bv.erratum


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.stem)
def test_every_part_samples_finite(path):
    for part in _parts(_load(path)):
        g = _sample_grid(part.surface, 7)
        assert g.shape == (7, 7, 3) and np.all(np.isfinite(g)), part.name
        # the cross-check grid of the part is modest
        assert part.samples[0] * part.samples[1] <= 64 * 64, part.name
