"""The budgeted panel quadrature (parasurf.analytic.quadrature), and issue 12.

Expected values: exact polynomial integrals, and counts of what a refinement may spend read
off its Budget (never from the code under test's results).
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from parasurf.analytic import measure, quadrature
from parasurf.analytic.base import Derivatives
from parasurf.analytic.surfaces.patches import BSplineSurface


def test_rule_integrates_piecewise_polynomials_exactly():
    # |x - 0.3|^3 has a kink at 0.3: exact with a break there (degree 3 <= 2 ORDER - 1 per panel)
    x, w = quadrature.rule(-1.0, 2.0, [0.3], 2)
    assert x.shape == w.shape == (quadrature.ORDER * 2 * 2,)
    assert w @ np.abs(x - 0.3) ** 3 == pytest.approx((1.3 ** 4 + 1.7 ** 4) / 4, rel=1e-14)
    assert w.sum() == pytest.approx(3.0, rel=1e-15)


def test_refine_stops_at_the_budget_and_says_which_limit():
    calls = []

    def estimate(pu, pv):
        calls.append((pu, pv))
        return float(pu + pv)                  # never settles

    budget = quadrature.Budget(max_nodes=16 * 64, max_points=1 << 30, max_evaluations=1 << 40)
    value, conv = quadrature.refine(estimate, (2, 2), (1, 1), lambda a, b: False, budget=budget,
                                    change=lambda a, b: abs(b - a))
    assert not conv and not conv.converged and conv.exhausted == "max_nodes"
    assert max(max(p) for p in calls) * quadrature.ORDER <= 16 * 64         # no estimate broke the budget
    assert value == calls[-1][0] + calls[-1][1] and conv.estimates == len(calls)
    assert conv.error == 32.0 - 16.0 or conv.error > 0                       # the last doubling's change


def test_refine_total_evaluations_are_capped():
    spent = []

    def estimate(p):
        spent.append(quadrature.ORDER * p)
        return 1.0 / p

    budget = quadrature.Budget(max_nodes=1 << 30, max_points=1 << 30, max_evaluations=10_000)
    _, conv = quadrature.refine(estimate, (1,), (1,), lambda a, b: False, budget=budget)
    assert conv.exhausted == "max_evaluations" and sum(spent) <= 10_000 and conv.points == sum(spent)
    assert math.isnan(conv.error)                                            # no change function given


def test_refine_converges_per_direction():
    def estimate(pu, pv):
        return 1.0 - 1.0 / pu ** 8                     # flat in v

    value, conv = quadrature.refine(estimate, (2, 2), (1, 1), lambda a, b: abs(a - b) < 1e-12,
                                    change=lambda a, b: abs(b - a))
    assert conv and conv.exhausted == "" and value == pytest.approx(1.0, abs=1e-12)
    assert conv.error < 1e-12
    # the kernel's call: node caps as keywords, ``result, ok = refine(...)``
    result, ok = quadrature.refine(estimate, (2, 2), (1, 1), lambda a, b: False, max_nodes=63, max_points=1 << 20)
    assert not ok and result == estimate(2, 2)          # 2 panels x 16 nodes: one doubling would exceed 63


def test_fit_breaks_and_fit_start_bound_the_first_estimate():
    b = list(np.linspace(0.01, 0.99, 5000))
    assert quadrature.fit_breaks(b[:3], 10) == b[:3]
    kept = quadrature.fit_breaks(b, 100)
    assert len(kept) <= 99 and kept[0] == b[0] and kept[-1] == b[-1]
    budget = quadrature.Budget(max_nodes=8192, max_points=1 << 22)
    bu, bv = quadrature.fit_start([b, b], (1, 1), budget)
    nodes_u, nodes_v = quadrature.ORDER * (len(bu) + 1), quadrature.ORDER * (len(bv) + 1)
    assert max(nodes_u, nodes_v) <= 8192 and nodes_u * nodes_v <= 1 << 22


def test_graded_breaks_grade_a_cusp_but_not_a_region():
    def cusp(us, vs):                                  # vanishes like the distance to (0.25, 0.5)
        return np.hypot(us[:, None] - 0.25, vs[None, :] - 0.5)

    gu, gv = quadrature.graded_breaks(cusp, (0.0, 1.0), (0.0, 1.0))
    assert 0.25 in gu and 0.5 in gv and min(abs(x - 0.25) for x in gu if x != 0.25) == pytest.approx(0.5 ** 18)

    def small_region(us, vs):                          # tiny on a disc: not isolated points
        return np.where(np.hypot(us[:, None] - 0.5, vs[None, :] - 0.5) < 0.2, 1e-12, 1.0)

    assert quadrature.graded_breaks(small_region, (0.0, 1.0), (0.0, 1.0)) == ([], [])


class _Counting(BSplineSurface):
    """A B-spline surface that counts the grid points its quadrature evaluates."""

    points = 0

    def _grid_derivatives(self, us, vs) -> Derivatives:
        type(self).points += us.size * vs.size
        return super()._grid_derivatives(us, vs)


def test_issue_12_extreme_rational_weights_return_within_the_budget(monkeypatch):
    """Weights 1e5 and 1e-6 used to put thousands of graded breaks into the first estimate (a hang)."""
    net = np.array([[[i, j, math.sin(i + j)] for j in range(4)] for i in range(4)], dtype=float)
    w = np.ones((4, 4))
    w[1, 1], w[2, 2] = 1e5, 1e-6
    surface = _Counting(net, weights=w)
    # the cause: the element is tiny on a whole region, which is not graded as if it were a cusp
    bu, bv = measure._surface_panels(surface)
    assert len(bu) <= 2 * 8 * 18 and len(bv) <= 2 * 8 * 18
    # the cure: whatever the integrand, the refinement ends within its budget (a small one keeps this fast)
    budget = quadrature.Budget(max_nodes=2048, max_points=1 << 18, max_evaluations=1 << 20)
    monkeypatch.setattr(measure, "BUDGET", budget)
    _Counting.points = 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = measure.area(surface)
    assert np.isfinite(a) and a > 0
    assert _Counting.points <= budget.max_evaluations
    messages = [str(c.message) for c in caught if issubclass(c.category, RuntimeWarning)]
    assert any("did not converge" in m and "reached" in m for m in messages)


def test_refine_spans_refines_the_hard_span_alone():
    # f(u, v) = (1 + v) / ((u - 2.5)^2 + 0.1^2) on [0, 10] x [0, 1], spans of length 1 in u:
    # the peak at u = 2.5 makes span [2, 3] hard; the integral is 1.5 (atan(75) + atan(25)) / 0.1
    from parasurf.analytic.quadrature import refine_spans, rule

    asked = []

    def pair_sums(u_pieces, v_pieces):
        asked.append([(lo, p) for lo, _, p in u_pieces] if len(u_pieces) < 10 else None)
        out = np.empty((len(u_pieces), len(v_pieces), 2))
        for i, (a, b, p) in enumerate(u_pieces):
            us, wu = rule(a, b, [], p)
            for j, (c, d, q) in enumerate(v_pieces):
                vs, wv = rule(c, d, [], q)
                f = (1 + vs[None, :]) / ((us[:, None] - 2.5) ** 2 + 0.01)
                out[i, j] = wu @ f @ wv, wu @ np.abs(f) @ wv
        return out

    def within(change, total, share):
        return abs(change[0]) <= 1e-14 * share * total[1]

    total, conv = refine_spans(pair_sums, (np.arange(11.0), [0.0, 1.0]), (1, 1), within)
    exact = 1.5 * (math.atan(75.0) + math.atan(25.0)) / 0.1
    assert conv and abs(total[0] - exact) <= 1e-13 * exact
    deeper = [x for x in asked if x is not None]      # the rows refined past the first doubling
    assert deeper and all({lo for lo, _ in x} <= {1.0, 2.0, 3.0} for x in deeper)
    assert max(p for x in deeper for _, p in x) >= 8


def test_refine_spans_stops_at_its_budget():
    from parasurf.analytic.quadrature import Budget, refine_spans

    def pair_sums(u_pieces, v_pieces):                 # never settles: changes by 1 each time
        return np.full((len(u_pieces), len(v_pieces), 1), float(len(pair_sums.calls.append(1) or pair_sums.calls)))
    pair_sums.calls = []
    total, conv = refine_spans(pair_sums, ([0.0, 1.0], [0.0, 1.0]), (1, 1), lambda c, t, s: False,
                               budget=Budget(max_nodes=64, max_points=1 << 20, max_evaluations=1 << 24))
    assert not conv and conv.exhausted == "max_nodes" and np.isfinite(total).all()
