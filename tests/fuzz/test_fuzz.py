"""Fuzzing the constructors, ``to_brep``, ``cross_check`` and ``export_step`` on random, plausible inputs (issue 12).

Hypothesis draws the inputs here; a worker process (tests/fuzz/_worker.py) builds and runs them,
so that a crash is the worker dying and a hang is the worker not answering within the per-input
time limit (then it is killed and started again). Every input must either work or raise
``ValueError`` or a ``ParasurfError`` with a message; anything else (another exception type, a
crash, a hang) is a finding. Derandomized (the same inputs every run), without shrinking and
without the example database, so that the suite's time stays bounded; the counts are printed
at the end (``pytest -s``). For a longer hunt: PARASURF_FUZZ_SCALE=10 (ten times the inputs) and
PARASURF_FUZZ_SEED=N (other inputs than the fixed ones).
"""
from __future__ import annotations

import json
import math
import os
import queue
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, seed, settings
from hypothesis import strategies as st

WORKER = Path(__file__).with_name("_worker.py")
#: seconds the worker may take to start (Python, numpy, OCP)
START_LIMIT = 120.0
#: more inputs, other inputs (see the module docstring)
SCALE = max(1, int(os.environ.get("PARASURF_FUZZ_SCALE", "1")))
SEED = os.environ.get("PARASURF_FUZZ_SEED")
#: seconds over which an input that works is listed as slow in the summary (not a failure)
SLOW = 10.0
#: per-input time limits: an input not done by then is a hang (generous: the machine may be busy)
CONSTRUCT_LIMIT, KERNEL_LIMIT = 20.0, 60.0


@dataclass
class Outcome:
    spec: dict
    stages: tuple
    outcome: str                 # ok, raised, crash, hang
    allowed: bool = True
    detail: dict = field(default_factory=dict)
    seconds: float = 0.0

    def describe(self) -> str:
        what = {"crash": f"crashed the worker (exit status {self.detail.get('code')})",
                "hang": f"no answer within {self.detail.get('limit')} s", "ok": "worked"}.get(self.outcome)
        if what is None:
            what = f"{self.detail.get('type')}: {self.detail.get('message')} at {self.detail.get('where')}"
        return f"{'/'.join(self.stages)} of {json.dumps(self.spec)}: {what}"


class Worker:
    """One worker process, restarted after a crash or a hang."""

    def __init__(self):
        self.proc = None
        self.replies: queue.Queue = queue.Queue()

    def _start(self) -> None:
        self.replies = queue.Queue()
        self.proc = subprocess.Popen([sys.executable, str(WORKER)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, start_new_session=True)
        threading.Thread(target=self._read, args=(self.proc.stdout, self.replies), daemon=True).start()
        assert self._reply(START_LIMIT) == {"ready": True}, "the fuzz worker did not start"

    @staticmethod
    def _read(stream, into: queue.Queue) -> None:
        for line in stream:
            into.put(json.loads(line))
        into.put(None)

    def _reply(self, limit: float):
        return self.replies.get(timeout=limit)

    def stop(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                os.killpg(self.proc.pid, 9)
            self.proc.wait()
            self.proc = None

    def run(self, spec: dict, stages: tuple, limit: float) -> Outcome:
        if self.proc is None:
            self._start()
        started = time.monotonic()
        outcome = self._ask(spec, stages, limit)
        outcome.seconds = time.monotonic() - started
        return outcome

    def _ask(self, spec: dict, stages: tuple, limit: float) -> Outcome:
        self.proc.stdin.write(json.dumps({"spec": spec, "stages": list(stages)}) + "\n")
        self.proc.stdin.flush()
        try:
            reply = self._reply(limit)
        except queue.Empty:
            self.stop()
            return Outcome(spec, stages, "hang", False, {"limit": limit})
        if reply is None:
            code = self.proc.wait()
            self.proc = None
            return Outcome(spec, stages, "crash", False, {"code": code})
        if reply["outcome"] == "ok":
            return Outcome(spec, stages, "ok")
        return Outcome(spec, stages, "raised", bool(reply["allowed"]), reply)


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    yield w
    w.stop()


TALLY: dict[str, list[Outcome]] = {}


@pytest.fixture(scope="module", autouse=True)
def _summary():
    yield
    tried = sum(len(v) for v in TALLY.values())
    bad = [o for v in TALLY.values() for o in v if not o.allowed]
    raised = sum(o.outcome == "raised" for v in TALLY.values() for o in v)
    per = ", ".join(f"{k} {len(v)}" for k, v in TALLY.items())
    slow = [o for v in TALLY.values() for o in v if o.allowed and o.seconds > SLOW]
    print(f"\nfuzz: {tried} inputs tried ({per}); {raised} raised an error, {len(bad)} finding(s), "
          f"{len(slow)} slower than {SLOW:g} s")
    for o in bad:
        print("  finding:", o.describe())
    for o in slow:
        print(f"  slow ({o.seconds:.1f} s):", o.describe())


# ---------------------------------------------------------------------------
# strategies: random but plausible inputs
# ---------------------------------------------------------------------------
coord = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
log_positive = st.floats(-3, 3).map(lambda x: round(math.exp(x), 6))        # 0.05 .. 20
weight = st.floats(-4, 4).map(lambda x: round(math.exp(x), 6))            # 0.018 .. 55


def point(dim: int = 3):
    return st.lists(coord, min_size=dim, max_size=dim)


def points(lo: int, hi: int, dim: int = 3):
    return st.lists(point(dim), min_size=lo, max_size=hi)


@st.composite
def lines(draw):
    p1 = draw(point())
    # sometimes a point (a degenerate line), sometimes a short segment (a small feature)
    near = st.lists(st.floats(-1e-3, 1e-3), min_size=3, max_size=3).map(lambda d: [a + b for a, b in zip(p1, d)])
    p2 = draw(st.one_of(point(), st.just(p1), near))
    return {"kind": "line", "p1": p1, "p2": p2}


@st.composite
def bsplines(draw, dim: int = 3):
    pts = draw(points(2, 8, dim))
    degree = draw(st.integers(1, 5))                 # sometimes more than the points allow
    spec = {"kind": "bspline", "points": pts, "degree": degree}
    if draw(st.booleans()):
        spec["weights"] = draw(st.lists(weight, min_size=len(pts), max_size=len(pts)))
    return spec


@st.composite
def ellipses(draw):
    t0 = draw(st.floats(0, 3))
    return {"kind": "ellipse", "a": draw(st.floats(-1, 50)), "b": draw(log_positive),
            "t_range": [t0, t0 + draw(st.floats(0.1, 2 * math.pi))], "center": draw(point())}


def curves():
    return st.one_of(lines(), bsplines(), ellipses(),
                     st.fixed_dictionaries({"kind": st.just("polyline"), "points": points(2, 6),
                                            "closed": st.booleans()}),
                     st.fixed_dictionaries({"kind": st.just("bezier"), "points": points(2, 6)}))


@st.composite
def profiles(draw):
    """A planar profile beside the x axis (y >= 0 mostly): what a revolution turns."""
    n = draw(st.integers(2, 6))
    xs = sorted(draw(st.lists(st.floats(-20, 20), min_size=n, max_size=n)))
    ys = draw(st.lists(st.floats(-1, 20), min_size=n, max_size=n))
    pts = [[x, y, 0.0] for x, y in zip(xs, ys)]
    if n == 2:
        return {"kind": "line", "p1": pts[0], "p2": pts[1]}
    return {"kind": "bspline", "points": pts, "degree": draw(st.integers(1, min(3, n - 1)))}


@st.composite
def grids(draw, lo: int, hi: int):
    """A control net over a plane with random heights and jitter: a plausible patch."""
    n, m = draw(st.integers(lo, hi)), draw(st.integers(lo, hi))
    size = draw(log_positive) * 5
    z = draw(st.lists(st.floats(-1, 1), min_size=n * m, max_size=n * m))
    return [[[size * i / (n - 1), size * j / (m - 1), size * z[i * m + j] / 2] for j in range(m)] for i in range(n)]


@st.composite
def bspline_surfaces(draw):
    net = draw(grids(2, 7))
    n, m = len(net), len(net[0])
    spec = {"kind": "bspline_surface", "net": net, "degree_u": draw(st.integers(1, max(1, min(3, n - 1)))),
            "degree_v": draw(st.integers(1, max(1, min(3, m - 1))))}
    if draw(st.booleans()):
        spec["weights"] = [draw(st.lists(weight, min_size=m, max_size=m)) for _ in range(n)]
    return spec


@st.composite
def sweeps(draw):
    profile = draw(st.one_of(lines(), profiles()))
    kind = draw(st.sampled_from(["sweep_translation", "sweep_helical", "sweep_general"]))
    if kind == "sweep_translation":
        return {"kind": kind, "profile": profile, "vector": draw(point())}
    if kind == "sweep_helical":
        return {"kind": kind, "profile": profile, "axis_point": draw(point()), "axis_direction": draw(point()),
                "pitch": draw(st.floats(-20, 20)), "turns": draw(st.floats(0.05, 3))}
    s1 = draw(st.floats(0.1, 2))
    pole = draw(st.one_of(st.none(), st.none(), st.floats(0.0, s1)))
    return {"kind": kind, "profile": profile, "angle": draw(st.floats(-3, 3)), "scale": draw(st.floats(-0.4, 2)),
            "shift": draw(point()), "s_range": [0.0, s1], "pole": pole}


def surfaces():
    return st.one_of(
        st.fixed_dictionaries({"kind": st.just("revolution"), "profile": profiles(), "axis_point": point(),
                               "axis_direction": st.sampled_from([[1, 0, 0], [0, 1, 0], [1, 1, 0]]),
                               "angle": st.floats(0.05, 2 * math.pi)}),
        sweeps(),
        st.fixed_dictionaries({"kind": st.just("ruled"), "c0": st.one_of(lines(), bsplines()),
                               "c1": st.one_of(lines(), bsplines())}),
        st.fixed_dictionaries({"kind": st.just("bilinear"), "corners": points(4, 4)}),
        st.builds(lambda net: {"kind": "bezier_surface", "net": net}, grids(2, 6)),
        bspline_surfaces(),
        st.fixed_dictionaries({"kind": st.just("sphere"), "r": log_positive, "center": point()}),
        st.fixed_dictionaries({"kind": st.just("torus"), "h": coord, "k": st.floats(1, 30), "a": log_positive,
                               "b": st.floats(0.05, 0.9)}),
    )


# ---------------------------------------------------------------------------
# the suites
# ---------------------------------------------------------------------------
def _fuzz(worker, name: str, strategy, stages: tuple, examples: int, limit: float) -> None:
    found = TALLY.setdefault(name, [])

    @settings(max_examples=examples * SCALE, deadline=None, derandomize=SEED is None, database=None,
              phases=(Phase.explicit, Phase.generate), suppress_health_check=list(HealthCheck))
    @given(strategy)
    def one(spec):
        found.append(worker.run(spec, stages, limit))

    (one if SEED is None else seed(int(SEED))(one))()
    bad = [o.describe() for o in found if not o.allowed]
    assert not bad, f"{len(bad)} of {len(found)} inputs:\n" + "\n".join(bad)


def test_curve_constructors(worker):
    _fuzz(worker, "curves", curves(), ("evaluate",), examples=80, limit=CONSTRUCT_LIMIT)


def test_surface_constructors(worker):
    _fuzz(worker, "surfaces", surfaces(), ("evaluate",), examples=80, limit=CONSTRUCT_LIMIT)


def test_to_brep(worker):
    _fuzz(worker, "to_brep", surfaces(), ("to_brep",), examples=25, limit=KERNEL_LIMIT)


def test_cross_check(worker):
    _fuzz(worker, "cross_check", surfaces(), ("cross_check",), examples=12, limit=KERNEL_LIMIT)


def test_export_step(worker):
    _fuzz(worker, "export_step", surfaces(), ("export_step",), examples=10, limit=KERNEL_LIMIT)
