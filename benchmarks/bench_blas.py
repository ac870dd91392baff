"""The analytic benchmarks with the BLAS thread count a user has (the default) against one pinned thread.

Each case runs in two fresh processes, one after the other in the same run: one with the
environment as a user has it (``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS`` and
``MKL_NUM_THREADS`` removed: OpenBLAS starts one thread per core) and one with
``OPENBLAS_NUM_THREADS=1``. parasurf pins BLAS to one thread around its own calls
(:mod:`parasurf._blas`), so the two should time the same; the target (issue 11) is the default
within 10 % of pinned on every case. The ratio is default time / pinned time (best of many
repeats in each process); the note gives the thread count the default process started with.

Cases: the bicubic B-spline surface of ``bench_patches`` (300 x 300 grid, its derivatives, 90,000
scattered points, grid curvature), the Fig. 6-10 mug (a revolution: 300 x 300 grid derivatives)
and the whole sphere cross-check at 256 x 256.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
TARGET = 1.10

#: the timing process: prints {case: best seconds} and the BLAS thread count it started with
_TIMER = r'''
import json, sys, time
sys.path.insert(0, sys.argv[1])
import numpy as np
import threadpoolctl
import parasurf as ps
from parasurf.analytic.differential import grid_curvature
from parasurf.analytic.surfaces.mug import mug
from parasurf.brep import build
from parasurf.check import cross_check
import bench_patches

def best(fn, repeats):
    fn()
    out = float("inf")
    for _ in range(repeats):
        t = time.perf_counter(); fn(); out = min(out, time.perf_counter() - t)
    return out

surface = bench_patches.make_surface()[0]
(u0, u1), (v0, v1) = surface.domain
us, vs = np.linspace(u0, u1, 300), np.linspace(v0, v1, 300)
rng = np.random.default_rng(7)
su, sv = rng.uniform(u0, u1, 90_000), rng.uniform(v0, v1, 90_000)
cup = mug()
(t0, t1), (p0, p1) = cup.domain
ts, ps_ = np.linspace(t0, t1, 300), np.linspace(p0, p1, 300)
sphere = ps.Sphere(2.0)
ball = build(sphere)
cases = {
    "B-spline grid 300 x 300": (lambda: surface.grid(us, vs), 60),
    "B-spline grid derivatives 300 x 300": (lambda: surface.grid_derivatives(us, vs), 40),
    "B-spline 90,000 scattered points": (lambda: surface.evaluate(su, sv), 15),
    "B-spline grid curvature 300 x 300": (lambda: grid_curvature(surface, us, vs), 20),
    "mug grid derivatives 300 x 300": (lambda: cup.grid_derivatives(ts, ps_), 20),
    "sphere cross_check 256 x 256": (lambda: cross_check(sphere, ball, samples=(256, 256)), 9),
}
threads = [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]
print(json.dumps({"threads": threads, "seconds": {k: best(fn, n) for k, (fn, n) in cases.items()}}))
'''


def _timed(pinned: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                          "MKL_NUM_THREADS")}
    if pinned:
        env["OPENBLAS_NUM_THREADS"] = "1"
    done = subprocess.run([sys.executable, "-c", _TIMER, str(HERE)], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"timing process ({'pinned' if pinned else 'default'}): {done.stderr.strip()[-400:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def run() -> list[dict]:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    default, pinned = _timed(False), _timed(True)
    rows = []
    for case, seconds in default["seconds"].items():
        ratio = seconds / pinned["seconds"][case]
        rows.append({"bench": "blas", "case": case, "library": "parasurf, default BLAS threads",
                     "seconds": seconds, "ratio": ratio, "target": f"<= {TARGET:.2f}x pinned",
                     "status": "PASS" if ratio <= TARGET else "FAIL",
                     "note": f"pinned: {pinned['seconds'][case] * 1e3:.3f} ms; default started with "
                             f"{default['threads']} BLAS threads; ratio: default / pinned; load {load:.2f}"})
    return rows


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    from run import table  # noqa: E402 - the table of benchmarks/run.py

    print(table(run()))
