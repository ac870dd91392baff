"""Composite Gauss-Legendre panel quadrature with budgeted refinement (numpy only).

The one quadrature behind the analytic measures (:mod:`parasurf.analytic.measure`) and the
kernel's face integrals: panels aligned with breakpoints (:func:`rule`), graded towards
isolated zeros of the surface element (:func:`graded_breaks`), doubled direction by direction
until the estimate settles (:func:`refine`). Every refinement runs under a :class:`Budget`
(nodes per direction, points per estimate, points in all), so it always ends: when the budget
runs out it returns its finest estimate with a :class:`Convergence` record saying so and how
much the last doubling changed it. The derivation notes are in ``docs/analytic.md``.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ._types import BoolArray, FloatArray, IndexArray

__all__ = ["ORDER", "Budget", "DEFAULT_BUDGET", "Convergence", "rule", "graded_breaks", "fit_breaks", "fit_start",
           "refine", "refine_spans", "piece_rules", "interior_breaks"]

#: Gauss-Legendre nodes per panel (exact for polynomials of degree 2 ORDER - 1 per panel)
ORDER = 16

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(ORDER)

T = TypeVar("T")


@dataclass(frozen=True)
class Budget:
    """What one refinement may spend; every limit is in quadrature nodes / points.

    Attributes
    ----------
    max_nodes : int
        Nodes per parameter direction of one estimate.
    max_points : int
        Grid points (product of the nodes per direction) of one estimate.
    max_evaluations : int
        Grid points summed over all estimates of the refinement.
    """

    max_nodes: int = 8192
    max_points: int = 1 << 22
    max_evaluations: int = 1 << 24


DEFAULT_BUDGET = Budget()


@dataclass(frozen=True)
class Convergence:
    """How a :func:`refine` ended. Truthy when it converged (``value, ok = refine(...)``).

    Attributes
    ----------
    converged : bool
        Every direction met the caller's test before the budget ran out.
    error : float
        ``change(previous, final)`` of the last doubling: an estimate of the error of the
        returned value (NaN when no ``change`` was given or only one estimate was made).
    estimates : int
        Estimates computed.
    points : int
        Grid points evaluated over all estimates.
    exhausted : str
        Which limit of the :class:`Budget` stopped it (``"max_nodes"``, ``"max_points"``,
        ``"max_evaluations"``), or ``""`` when it converged.
    """

    converged: bool
    error: float
    estimates: int
    points: int
    exhausted: str = ""

    def __bool__(self) -> bool:
        return self.converged


def interior_breaks(values: Sequence[float] | FloatArray, lo: float, hi: float) -> FloatArray:
    """Sorted unique values strictly inside (lo, hi), those within 1e-13 of an end dropped.

    Parameters
    ----------
    values : array_like, any shape
    lo, hi : float

    Returns
    -------
    ndarray, (k,)
    """
    vals = np.asarray(values, dtype=np.float64).ravel()
    eps = 1e-13 * max(1.0, abs(lo), abs(hi))
    return np.unique(vals[(vals > lo + eps) & (vals < hi - eps)])


def rule(lo: float, hi: float, breaks: Sequence[float] | FloatArray, per_span: int) -> tuple[FloatArray, FloatArray]:
    """Composite Gauss-Legendre nodes and weights on [lo, hi], ``per_span`` equal panels per span.

    Parameters
    ----------
    lo, hi : float
    breaks : sequence of float
        Sorted interior span ends.
    per_span : int
        Panels per span, >= 1.

    Returns
    -------
    (ndarray, ndarray), each (ORDER * per_span * (len(breaks) + 1),)
        Nodes and weights.
    """
    edges = [lo, *(float(b) for b in breaks), hi]
    cuts = np.concatenate([np.linspace(a, b, per_span + 1)[:-1] for a, b in zip(edges[:-1], edges[1:])] + [[hi]])
    a, b = cuts[:-1, None], cuts[1:, None]
    x = 0.5 * (a + b) + 0.5 * (b - a) * _GL_NODES
    w = 0.5 * (b - a) * _GL_WEIGHTS
    return x.ravel(), w.ravel()


def fit_breaks(breaks: Sequence[float] | FloatArray, max_spans: int) -> list[float]:
    """At most ``max_spans - 1`` of the sorted ``breaks``, evenly chosen, so a start fits a budget.

    Parameters
    ----------
    breaks : sequence of float
        Sorted interior breakpoints.
    max_spans : int
        Spans allowed, >= 1.

    Returns
    -------
    list of float
        ``breaks`` unchanged when they fit, else an evenly spaced selection of them.
    """
    b = [float(x) for x in breaks]
    keep = max(0, max_spans - 1)
    if len(b) <= keep:
        return b
    if keep == 0:
        return []
    idx = np.unique(np.round(np.linspace(0, len(b) - 1, keep)).astype(np.intp))
    return [b[int(i)] for i in idx]


def fit_start(breaks: Sequence[Sequence[float]], start: Sequence[int], budget: Budget = DEFAULT_BUDGET,
              ) -> list[list[float]]:
    """The breakpoints of every direction thinned (:func:`fit_breaks`) so the starting estimate
    of :func:`refine` fits ``budget`` (nodes per direction and points).

    Parameters
    ----------
    breaks : sequence of sequences of float
        Sorted interior breakpoints per direction.
    start : sequence of int
        Starting panels per span per direction.
    budget : Budget

    Returns
    -------
    list of list of float
        The breakpoints to use, unchanged when they already fit.
    """
    caps = [max(1, budget.max_nodes // (ORDER * p)) for p in start]
    spans = [min(len(b) + 1, c) for b, c in zip(breaks, caps)]
    while math.prod(ORDER * p * s for p, s in zip(start, spans)) > budget.max_points and max(spans) > 1:
        k = spans.index(max(spans))
        spans[k] = max(1, spans[k] // 2)
    return [fit_breaks(b, s) for b, s in zip(breaks, spans)]


def _grading_coordinates(mask: BoolArray, axis: int, coords: FloatArray, max_points: int) -> list[float]:
    """Coordinates along ``axis`` of isolated zeros, or none when there are too many to be isolated."""
    found = coords[np.nonzero(mask.any(axis=1 - axis))[0]]
    return [] if found.size > max_points else [float(c) for c in found]


def graded_breaks(normal_length: Callable[[FloatArray, FloatArray], FloatArray], u_range: tuple[float, float],
                  v_range: tuple[float, float], n: int = 129, levels: int = 18,
                  max_points: int = 8) -> tuple[list[float], list[float]]:
    """Extra panel edges grading towards isolated points where the normal vanishes.

    A cusp of a boundary curve (the ruled surface of Sec. 6-8) makes |Q_u x Q_v| vanish like
    the distance to one point: a conical kink that Gauss rules converge to only algebraically.
    Panels halving towards that point (``levels`` times) restore fast convergence. Points are
    found on an n x n grid (boundaries included) where |n| <= 1e-9 of its maximum and that are
    isolated: not on a whole grid line of such points (a pole edge, whose integrand sin(theta)
    is smooth), and at most ``max_points`` grid coordinates per direction (more is a region
    where the element is merely small, e.g. next to a huge rational weight, not a cusp; grading
    it would only multiply the panels).

    Parameters
    ----------
    normal_length : callable
        ``normal_length(us, vs)`` gives |Q_u x Q_v| on the tensor grid of the 1-D arrays us x vs,
        (n, n), U major (a grid evaluator: no per-point basis).
    u_range, v_range : (float, float)
    n, levels, max_points : int

    Returns
    -------
    (list of float, list of float)
        Extra breaks in u and in v, sorted (possibly empty).
    """
    (u0, u1), (v0, v1) = u_range, v_range
    us, vs = np.linspace(u0, u1, n), np.linspace(v0, v1, n)
    with np.errstate(invalid="ignore"):
        a = np.nan_to_num(np.asarray(normal_length(us, vs), dtype=np.float64).reshape(n, n), nan=0.0)
    top = float(a.max()) if a.size else 0.0
    if not top > 0:
        return [], []
    sing = a <= 1e-9 * top
    isolated = sing & ~sing.all(axis=1, keepdims=True) & ~sing.all(axis=0, keepdims=True)
    out: list[list[float]] = []
    for axis, (lo, hi, coords) in enumerate(((u0, u1, us), (v0, v1, vs))):
        found: set[float] = set()
        for c in _grading_coordinates(isolated, axis, coords, max_points):
            found.add(c)
            for k in range(1, levels + 1):
                h = (hi - lo) * 0.5 ** k
                found.update(x for x in (c - h, c + h) if lo < x < hi)
        out.append(sorted(found))
    return out[0], out[1]


def _points(panels: Sequence[int], spans: Sequence[int]) -> tuple[int, int]:
    """(largest nodes per direction, grid points) of an estimate with ``panels`` per span."""
    nodes = [ORDER * p * s for p, s in zip(panels, spans)]
    return max(nodes), math.prod(nodes)


def _over(budget: Budget, panels: Sequence[int], spans: Sequence[int], spent: int) -> str:
    """The limit of ``budget`` that an estimate with ``panels`` would break ("" if none)."""
    nodes, points = _points(panels, spans)
    if nodes > budget.max_nodes:
        return "max_nodes"
    if points > budget.max_points:
        return "max_points"
    if spent + points > budget.max_evaluations:
        return "max_evaluations"
    return ""


def refine(estimate: Callable[..., T], start: Sequence[int], spans: Sequence[int], converged: Callable[[T, T], bool],
           *, budget: Budget = DEFAULT_BUDGET, change: Callable[[T, T], float] | None = None,
           max_nodes: int | None = None, max_points: int | None = None) -> tuple[T, Convergence]:
    """Double the panels per span of each direction in turn until every direction has converged.

    A revolution is constant in phi and a patch may be flat in one direction, so each direction
    stops refining on its own. The starting estimate is always computed (size it to the budget
    with :func:`fit_breaks`); a doubling that would break the budget is not, and the finest
    estimate so far is returned instead.

    Parameters
    ----------
    estimate : callable
        ``estimate(*panels)`` gives a result for ``panels[i]`` panels per span in direction i.
    start : sequence of int
        Starting panels per span, one per direction.
    spans : sequence of int
        Spans per direction (breakpoints + 1).
    converged : callable
        ``converged(old, new)``: whether a doubling changed the result by less than the tolerance.
    budget : Budget
        Limits; ``max_nodes`` / ``max_points`` override its fields when given.
    change : callable, optional
        ``change(old, new)`` as a float, recorded as :attr:`Convergence.error`.

    Returns
    -------
    (result, Convergence)
        The finest result and how the refinement ended.
    """
    if max_nodes is not None or max_points is not None:
        budget = Budget(budget.max_nodes if max_nodes is None else max_nodes,
                        budget.max_points if max_points is None else max_points, budget.max_evaluations)
    panels = list(start)
    cur = estimate(*panels)
    spent, count, error = _points(panels, spans)[1], 1, math.nan
    done = [False] * len(panels)
    while not all(done):
        for axis in range(len(panels)):
            if done[axis]:
                continue
            trial = [2 * p if i == axis else p for i, p in enumerate(panels)]
            limit = _over(budget, trial, spans, spent)
            if limit:
                return cur, Convergence(False, error, count, spent, limit)
            new = estimate(*trial)
            spent, count = spent + _points(trial, spans)[1], count + 1
            done[axis] = converged(cur, new)
            error = change(cur, new) if change is not None else math.nan
            panels, cur = trial, new
    return cur, Convergence(True, error, count, spent)


Piece = tuple[float, float, int]


def piece_rules(pieces: Sequence[Piece]) -> tuple[FloatArray, FloatArray, IndexArray]:
    """The composite rules of pieces (lo, hi, panels) end to end: nodes, weights, and where each
    piece's nodes start (for ``np.add.reduceat``)."""
    parts = [rule(a, b, [], p) for a, b, p in pieces]
    starts = np.cumsum([0] + [r[0].size for r in parts[:-1]])
    return np.concatenate([r[0] for r in parts]), np.concatenate([r[1] for r in parts]), starts


def refine_spans(pair_sums: Callable[[list[Piece], list[Piece]], FloatArray], edges: Sequence[Sequence[float]],
                 start: Sequence[int], within: Callable[[FloatArray, FloatArray, float], bool], *,
                 fixed: Sequence[bool] = (False, False),
                 budget: Budget = DEFAULT_BUDGET) -> tuple[FloatArray, Convergence]:
    """Sums over a rectangle refined span by span: :func:`refine` for integrands hard in a few spans.

    Every span of U and V (between ``edges``) starts with ``start`` panels. In turn per
    direction, the spans not yet settled have their panels doubled; a span settles when the
    sums of its row (column) of span pairs change by at most its share (1 / spans) of the
    caller's tolerance, ``within(change, total, share)`` with ``change`` the summed absolute
    changes of that row and ``total`` the current total. A ``fixed`` direction is exact as it
    starts. One hard span (a sharp turn of a profile) no longer doubles the easy ones.

    Parameters
    ----------
    pair_sums : callable
        ``pair_sums(u_pieces, v_pieces)``, each a list of (lo, hi, panels): the sums (any
        number k of them) over every pair of pieces, (len(u_pieces), len(v_pieces), k).
    edges : (sequence of float, sequence of float)
        Span edges per direction, the ends included.
    start : (int, int)
    within : callable
    fixed : (bool, bool)
    budget : Budget
        Nodes per direction, points of one evaluation, points of all.

    Returns
    -------
    (ndarray (k,), Convergence)
        The total over all span pairs and how the refinement ended (the finest total when a
        limit of ``budget`` stopped it).
    """
    panels = [np.full(len(e) - 1, s) for e, s in zip(edges, start)]
    every = [np.arange(len(e) - 1) for e in edges]

    def pieces(axis: int, which: IndexArray, counts: IndexArray) -> list[Piece]:
        return [(float(edges[axis][j]), float(edges[axis][j + 1]), int(p)) for j, p in zip(which, counts)]
    sums = pair_sums(pieces(0, every[0], panels[0]), pieces(1, every[1], panels[1]))
    spent, count, error = ORDER * ORDER * int(panels[0].sum() * panels[1].sum()), 1, math.nan
    todo = [np.empty(0, dtype=int) if fixed[k] else every[k] for k in (0, 1)]
    while todo[0].size or todo[1].size:
        for axis in (0, 1):
            which, other = todo[axis], 1 - axis
            if not which.size:
                continue
            trial = 2 * panels[axis][which]
            nodes = ORDER * int(panels[axis].sum() - panels[axis][which].sum() + trial.sum())
            points = ORDER * ORDER * int(trial.sum() * panels[other].sum())
            limit = ("max_nodes" if nodes > budget.max_nodes else "max_points" if points > budget.max_points
                     else "max_evaluations" if spent + points > budget.max_evaluations else "")
            if limit:
                return sums.sum(axis=(0, 1)), Convergence(False, error, count, spent, limit)
            spent, count = spent + points, count + 1
            mine, theirs = pieces(axis, which, trial), pieces(other, every[other], panels[other])
            new = pair_sums(mine, theirs) if axis == 0 else pair_sums(theirs, mine)
            old = sums[which] if axis == 0 else sums[:, which]
            total = sums.sum(axis=(0, 1)) - old.sum(axis=(0, 1)) + new.sum(axis=(0, 1))
            change = np.abs(new - old).sum(axis=other)          # per span of this direction
            error = float(change.sum(axis=0).max())
            settled = np.array([within(c, total, 1.0 / len(every[axis])) for c in change], dtype=bool)
            if axis == 0:
                sums[which] = new
            else:
                sums[:, which] = new
            panels[axis][which] = trial
            todo[axis] = which[~settled]
    return sums.sum(axis=(0, 1)), Convergence(True, error, count, spent)
