"""Serial against ``--jobs``: the gallery's wall time, a 200-part family's variants per minute.

Every case runs the installed ``parasurf`` command in a fresh process, as a user runs it (imports
included), first with ``--jobs 1`` and then with ``--jobs N`` (N = the cores of this process), one
after the other in the same run; the ratio is serial time / parallel time (> 1: the workers win).
The load average is printed before and after each pair: on a machine shared with other work the
ratio is bounded by the cores left free, not by parasurf.

- gallery: ``parasurf gallery`` (STEP + STL, pictures), target >= 1.8x with 2 cores (issue 11).
- family: a part script whose ``parts()`` yields 200 cylinders, cones and tori of varying sizes,
  built to STEP without pictures (a catalogue's run); variants per minute for both.
- ceiling: the same pure-Python loop in one process N times, then in N processes at once: what
  this machine gives N processes at this moment (on a quiet machine N; on a shared one less), the
  bound any ``--jobs`` ratio is to be read against.
- worker start: seconds until every worker has returned its first (small) part, with the ``spawn``
  start method parasurf uses and with ``forkserver`` (no OCP preloaded: forking a process that has
  imported the kernel is what spawn avoids), to show what the start method costs.

``PARASURF_BENCH_FAMILY=N`` sets another family size (a quick run); tests never time anything.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
PARASURF = Path(sys.executable).with_name("parasurf")
FAMILY_SIZE = int(os.environ.get("PARASURF_BENCH_FAMILY", "200"))
GALLERY_TARGET = 1.8

_FAMILY = '''
"""A family of {count} variants: cylinders, cones and tori of varying sizes (benchmarks/bench_parallel.py)."""
import parasurf as ps


def parts():
    for i in range({count}):
        size = 1.0 + 0.05 * (i % 40)
        if i % 3 == 0:
            yield ps.Part(f"cylinder_{{i:03d}}", ps.Cylinder(size, 2.0 * size), solid=False)
        elif i % 3 == 1:
            yield ps.Part(f"cone_{{i:03d}}", ps.Cone(size, 0.5 * size, 3.0), solid=False)
        else:
            yield ps.Part(f"torus_{{i:03d}}", ps.Torus(0.0, 3.0 * size, size, 0.8 * size))
'''


def _jobs() -> int:
    from parasurf.app import parallel

    return parallel.default_jobs()


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _parasurf(args: list[str]) -> float:
    """Wall seconds of one ``parasurf`` command (its output discarded; a failure raises)."""
    started = time.perf_counter()
    done = subprocess.run([str(PARASURF), *args, "--no-progress"], stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - started
    if done.returncode not in (0, 1):   # 1: a part failed its check, which times the same
        raise RuntimeError(f"parasurf {' '.join(args)}: exit {done.returncode}: {done.stderr.strip()[-300:]}")
    return seconds


def _pair(args: list[str], jobs: int) -> tuple[float, float, str]:
    """(serial seconds, parallel seconds, load note) of one command at --jobs 1 and --jobs ``jobs``."""
    before = _load()
    serial = _parasurf([*args, "--jobs", "1"])
    parallel = _parasurf([*args, "--jobs", str(jobs)])
    return serial, parallel, f"load {before:.2f} -> {_load():.2f} on {os.cpu_count()} cpus"


def _gallery(folder: Path, jobs: int) -> list[dict]:
    serial, parallel, load = _pair(["gallery", "-o", str(folder / "gallery")], jobs)
    ratio = serial / parallel
    return [{"bench": "parallel", "case": "gallery, serial", "library": "parasurf --jobs 1", "seconds": serial,
             "note": load},
            {"bench": "parallel", "case": f"gallery, --jobs {jobs}", "library": f"parasurf --jobs {jobs}",
             "seconds": parallel, "ratio": ratio, "target": f">= {GALLERY_TARGET}x",
             "status": "PASS" if ratio >= GALLERY_TARGET else "FAIL", "note": f"serial / parallel; {load}"}]


def _family(folder: Path, jobs: int) -> list[dict]:
    script = folder / "family.py"
    script.write_text(textwrap.dedent(_FAMILY.format(count=FAMILY_SIZE)))
    args = ["build", str(script), "-o", str(folder / "family"), "--format", "step", "--no-pictures"]
    serial, parallel, load = _pair(args, jobs)
    rows = []
    for label, seconds in (("--jobs 1", serial), (f"--jobs {jobs}", parallel)):
        rows.append({"bench": "parallel", "case": f"family of {FAMILY_SIZE}, {label}", "library": f"parasurf {label}",
                     "seconds": seconds, "points": FAMILY_SIZE, "points_per_s": FAMILY_SIZE / seconds,
                     "note": f"{60 * FAMILY_SIZE / seconds:.0f} variants per minute; {load}"})
    rows[-1]["ratio"] = serial / parallel
    return rows


#: a pure-Python loop (no BLAS, no I/O, no allocation) that prints its own seconds: CPU and nothing else
_SPIN = ("import time; t = time.perf_counter(); s = 0\nfor i in range(10_000_000): s += i\n"
         "print(time.perf_counter() - t)")


def _spins(count: int, at_once: bool) -> list[float]:
    """The loop's seconds in ``count`` processes, started together or one after another."""
    def start():
        return subprocess.Popen([sys.executable, "-c", _SPIN], stdout=subprocess.PIPE, text=True)

    if at_once:
        children = [start() for _ in range(count)]
        return [float(child.communicate()[0]) for child in children]
    return [float(start().communicate()[0]) for _ in range(count)]


def _ceiling(folder: Path, jobs: int) -> list[dict]:
    load = _load()
    serial = sum(_spins(jobs, at_once=False))
    parallel = max(_spins(jobs, at_once=True))
    return [{"bench": "parallel", "case": f"ceiling: {jobs} CPU loops", "library": "one after another",
             "seconds": serial, "note": f"load {load:.2f}"},
            {"bench": "parallel", "case": f"ceiling: {jobs} CPU loops", "library": f"{jobs} at once",
             "seconds": parallel, "ratio": serial / parallel,
             "note": f"what the machine gives {jobs} processes now (best {jobs}x); load {load:.2f} -> {_load():.2f}"}]


def _first_results(method: str, jobs: int, script: Path) -> float:
    """Seconds until ``jobs`` workers started with ``method`` have each returned one part."""
    from parasurf.app import parallel, scripts

    tasks = parallel.tasks_of([(script, part) for part in scripts.load_parts(script)])[:jobs]
    options = parallel.Options(None, (), "mm", False, (8, 8))
    started, seen = time.perf_counter(), []
    parallel.run_in_processes(tasks, options, jobs, seen.append, start_method=method)
    assert all(o.record is not None for o in seen), seen
    return time.perf_counter() - started


def _worker_start(folder: Path, jobs: int) -> list[dict]:
    script = folder / "start.py"
    script.write_text(textwrap.dedent(_FAMILY.format(count=jobs)))
    rows, load = [], _load()
    spawn = _first_results("spawn", jobs, script)
    forkserver = _first_results("forkserver", jobs, script)
    for method, seconds in (("spawn", spawn), ("forkserver", forkserver)):
        rows.append({"bench": "parallel", "case": f"{jobs} workers to a first part", "library": method,
                     "seconds": seconds, "note": f"load {load:.2f} -> {_load():.2f}"})
    rows[0]["ratio"] = forkserver / spawn
    rows[0]["note"] += "; ratio: forkserver time / spawn time"
    return rows


def run() -> list[dict]:
    jobs = max(2, _jobs())
    rows: list[dict] = []
    with tempfile.TemporaryDirectory(prefix="parasurf-bench-parallel-") as tmp:
        folder = Path(tmp)
        for case in (_ceiling, _worker_start, _gallery, _family, _ceiling):
            rows.extend(case(folder, jobs))
            print(f"  {case.__name__.strip('_')}: " + "; ".join(f"{r['case']} {r['seconds']:.1f} s" for r in rows[-2:]),
                  flush=True)
    return rows


if __name__ == "__main__":
    sys.path.insert(0, str(HERE))
    from run import table  # noqa: E402 - the table of benchmarks/run.py

    print(table(run()))
