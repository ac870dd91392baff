"""The issue-8 example parts build into valid solids whose accurate volume (kernel.props) is the
independent closed form or integral each script derives in its docstring (``VOLUMES``), which
analytic.solids reproduces too."""
from __future__ import annotations

import runpy
from pathlib import Path

import pytest

from parasurf.analytic.solids import solid_measures
from parasurf.brep import build
from parasurf.kernel import guard, props

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = ["part_tube_bspline", "part_transition_duct", "part_elbow", "part_loft_three", "part_glass_hollow"]


def _cases():
    out = []
    for stem in SCRIPTS:
        ns = runpy.run_path(str(EXAMPLES / f"{stem}.py"))
        for part in ns["PARTS"]:
            out.append(pytest.param(stem, part.name, id=part.name))
    return out


def _load(stem, name):
    ns = runpy.run_path(str(EXAMPLES / f"{stem}.py"))
    return next(p for p in ns["PARTS"] if p.name == name), ns["VOLUMES"][name]


def _options(part):
    options = {"solid": part.solid, **part.build_options}
    if part.thickness is not None:
        options.update(thickness=part.thickness, side=part.side)
    return options


@pytest.mark.parametrize("stem, name", _cases())
def test_example_volume_is_its_closed_form(stem, name):
    part, volume = _load(stem, name)
    b = build(part.surface, **_options(part))
    assert type(b.shape).__name__ == "Solid" and guard.analyzer_ok(b.shape.wrapped)
    brep = props.props(b.shape).volume
    # exact constructions to rounding; fitted ones to 1e-7 (issue 8 asks 1e-6 of the examples)
    assert abs(brep - volume) <= (1e-9 if b.exact else 1e-7) * volume, (brep, volume)
    formula = solid_measures(part.surface, **{k: v for k, v in _options(part).items() if k in ("solid", "thickness",
                                                                                                "side")})
    assert abs(formula.volume - volume) <= 1e-10 * volume
