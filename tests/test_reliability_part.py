"""``Part`` checks every field when it is made; names are unique ignoring case before any kernel call (issue 12)."""
from __future__ import annotations

import textwrap

import pytest

import parasurf as ps
from parasurf.app import pipeline, scripts
from parasurf.errors import UserError


def _part(**kw):
    kw.setdefault("name", "ok")
    kw.setdefault("surface", ps.Sphere(2.0))
    return ps.Part(**kw)


@pytest.mark.parametrize("name, words", [
    ("", "non-empty"),
    ("a b", "not allowed: ' '"),
    ("a/b", "not allowed: '/'"),
    ("a:b", "not allowed: ':'"),
    ("a.b", "not allowed: '.'"),
    ("tab\there", "not allowed"),
    ("crème", "not allowed: 'è'"),        # macOS stores it decomposed, Windows and Linux composed
    ("x" * 101, "at most 100 characters, got 101"),
    ("x" * 245, "got 245"),
    ("CON", "device name Windows reserves"),
    ("nul", "device name Windows reserves"),
    ("Com1", "device name Windows reserves"),
    ("lpt9", "device name Windows reserves"),
    (3, "expected a non-empty str"),
])
def test_bad_names_are_refused_when_made(name, words):
    with pytest.raises(ValueError, match="^name: ") as err:
        _part(name=name)
    assert words in str(err.value)


@pytest.mark.parametrize("name", ["x" * 100, "CONSOLE", "com10", "a-b_C9", "_", "NULL"])
def test_good_names(name):
    assert _part(name=name).name == name


@pytest.mark.parametrize("field, value, words", [
    ("flag", "", "flag: expected a non-empty reason"),
    ("flag", "two\nlines", "flag: expected one line"),
    ("flag", 3, "flag: expected a str or None"),
    ("description", "a\nb", "description: expected one line"),
    ("equations", "6-1", "equations: expected a tuple of str"),
    ("equations", ("6-1", 2), "equations: expected non-empty str entries"),
    ("color", (1, 0, 2), "color: expected three numbers in [0, 1]"),
    ("color", (0.1, 0.2), "color: expected three numbers in [0, 1]"),
    ("color", (0.1, float("nan"), 0.2), "color"),
    ("solid", 1, "solid: expected 'auto', True or False"),
    ("solid", "yes", "solid: expected 'auto', True or False"),
    ("samples", (64,), "samples: expected two integers >= 2"),
    ("samples", (1, 8), "samples: expected an integer >= 2"),
    ("samples", (8.5, 8), "samples: expected an integer"),
    ("samples", (2000, 2000), "samples: at most 1024 per direction and 262144 in all"),
    ("samples", (1000, 1000), "262144 in all"),
    ("thickness", 0.0, "thickness: expected a number > 0"),
    ("thickness", float("inf"), "thickness: expected a finite number"),
    ("thickness", 1e6, "thickness: expected at most 1 x the part's size"),
    ("book", ps.BookValue("p", (0.0, 0.0), (1, 2, 3), (1, 2, 3)), "book: expected a tuple of BookValue"),
    ("book", ("x",), "book: expected BookValue entries"),
    ("build_options", [("tolerance", 1e-3)], "build_options: expected a dict"),
    ("build_options", {1: 2}, "build_options: expected keyword names"),
    ("build_options", {"tolerance": -1e-3}, "build_options['tolerance']: expected a number > 0"),
    ("build_options", {"tolerance": "fine"}, "build_options['tolerance']: expected a real number"),
    ("build_options", {"solid": True}, "'solid' is a field of the part"),
    ("build_options", {"thickness": 2.0}, "'thickness' is a field of the part"),
    ("build_options", {"hook": print}, "build_options['hook']: expected plain data"),
    ("build_options", {"x": float("nan")}, "build_options['x']: expected plain data"),
])
def test_bad_fields_are_refused_when_made(field, value, words):
    with pytest.raises(ValueError) as err:
        _part(**{field: value})
    assert words in str(err.value), str(err.value)
    assert str(err.value).startswith(field), str(err.value)   # the message names the field


def test_thickness_bound_is_the_parts_size():
    # Sphere of radius 2: the bounding-box diagonal is 4 sqrt(3) (Surface.extent()).
    size = ps.Sphere(2.0).extent()
    assert _part(thickness=size).thickness == size
    with pytest.raises(ValueError, match="bounding-box diagonal 6.9282"):
        _part(thickness=size * 1.01)


def test_fields_are_normalised_and_copied():
    options = {"tolerance": 1e-4}
    p = _part(color=[1, 0, 0], equations=["6-2"], samples=[8, 9], build_options=options, solid=False)
    options["tolerance"] = 1.0
    assert p.color == (1.0, 0.0, 0.0) and p.equations == ("6-2",) and p.samples == (8, 9)
    assert p.build_options == {"tolerance": 1e-4}      # the caller's later change is not the part's
    assert p.solid is False


def test_book_values_are_checked():
    with pytest.raises(ValueError, match="params: expected 2 numbers"):
        ps.BookValue("Q", (0.5,), (1, 2, 3), (1, 2, 3))
    with pytest.raises(ValueError, match="book"):
        ps.BookValue("Q", (0.5, 0.5), (1, float("nan"), 3), (1, 2, 3))
    with pytest.raises(ValueError, match="label"):
        ps.BookValue("", (0.5, 0.5), (1, 2, 3), (1, 2, 3))


def test_part_checks_run_in_the_script_at_its_line(tmp_path):
    path = tmp_path / "long.py"
    path.write_text(f"import parasurf as ps\n\nPARTS = [ps.Part({'n' * 245!r}, ps.Sphere(1.0))]\n")
    with pytest.raises(UserError, match=r"long\.py:3: ValueError: name: expected at most 100 characters"):
        scripts.load_parts(path)


# ---------------------------------------------------------------------------
# names unique ignoring case, before any kernel work
# ---------------------------------------------------------------------------
def _write(path, text):
    path.write_text(textwrap.dedent(text))
    return path


def test_names_differing_in_case_in_one_script(tmp_path):
    path = _write(tmp_path / "twins.py", """\
        import parasurf as ps
        PARTS = [ps.Part("Same", ps.Sphere(1.0)), ps.Part("same", ps.Sphere(2.0))]
        """)
    with pytest.raises(UserError) as err:
        scripts.load_parts(path)
    assert "'Same' and 'same' differ only in case" in str(err.value)


def test_names_differing_in_case_across_scripts_name_both(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(pipeline, "_build", lambda part: calls.append(part.name))
    a = _write(tmp_path / "a.py", "import parasurf as ps\nPARTS = [ps.Part('Bracket', ps.Sphere(1.0))]\n")
    b = _write(tmp_path / "b.py", "import parasurf as ps\nPARTS = [ps.Part('BRACKET', ps.Sphere(1.0))]\n")
    with pytest.raises(UserError) as err:
        pipeline.run([a, b], tmp_path / "out")
    message = str(err.value)
    assert "'BRACKET' differs only in case from 'Bracket'" in message and str(a) in message and str(b) in message
    assert calls == [] and not (tmp_path / "out").exists()

