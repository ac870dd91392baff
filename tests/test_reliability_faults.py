"""Fault injection: ``parasurf build`` killed at many points never leaves a partial file under a final name (issue 12).

Runs of a small two-part build are killed with SIGKILL and SIGTERM, at stages reached through the
fault-injection pause (``PARASURF_FAULT_PAUSE``: the folder just locked, a temporary file written,
a temporary file checked) and at progress events (at once, after each finished part). After every
kill each file under a final name must be complete (STEP read back by OpenCascade, STL parsed, PNG ends with its IEND chunk,
report.json parsed and naming only files that exist); temporary files may be left by SIGKILL and
must be gone after the next complete run. The figures are printed (``pytest -s``).
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _folders import locked_by_other  # shared with the other child-process tests
from parasurf.app import outdir
from parasurf.io import atomic

pytestmark = pytest.mark.slow   # fifteen real builds, fourteen of them killed: about a minute

CONSOLE = Path(sys.executable).with_name("parasurf")

SCRIPT = """\
import parasurf as ps
PARTS = [ps.Part("a", ps.Sphere(1.0)), ps.Part("b", ps.Revolution(ps.Line([0, 1, 0], [6, 1, 0])))]
"""

#: (signal, stage of the pause at which it is sent)
STAGED = [(sig, stage) for stage in ("locked", "written", "checked") for sig in (signal.SIGKILL, signal.SIGTERM)]
#: (signal, finished parts the run has reported on stderr before it is sent): at once (the interpreter
#: starting), after the first part, after the second (the report being written). Events, not delays:
#: a faster build moves nothing (fixed delays of up to 4 s outlived a run of 2.5 s)
EVENTS = [(sig, parts) for parts in (0, 1, 2) for sig in (signal.SIGKILL, signal.SIGTERM)]


def _start(script: Path, out: Path, pause: str | None) -> subprocess.Popen:
    env = dict(os.environ)
    env.pop(atomic.PAUSE_VARIABLE, None)
    if pause:
        env[atomic.PAUSE_VARIABLE] = pause
    return subprocess.Popen([str(CONSOLE), "build", str(script), "-o", str(out), "--jobs", "1"], cwd=script.parent,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _temporaries(out: Path) -> list[Path]:
    return sorted(p for p in out.rglob(".*") if atomic.is_temporary(p.name))


def _reached(stage: str, out: Path, before: set) -> bool:
    if stage == "locked":
        return locked_by_other(out)
    return bool(set(_temporaries(out)) - before)


def _await_parts(proc: subprocess.Popen, parts: int) -> None:
    """Read the run's stderr until it has reported ``parts`` finished parts (or ended)."""
    seen = 0
    while seen < parts:
        line = proc.stderr.readline()
        if not line:
            return
        seen += line.startswith("parasurf: [")


def _kill(proc: subprocess.Popen, sig: int) -> tuple[int, str]:
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=90)
    finally:
        # what the run forked (the kernel's checks) goes with it; the run itself if it hung
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return proc.returncode, err


def _complete(path: Path) -> None:
    """Raise AssertionError unless ``path`` (a final name) holds a whole file of its kind."""
    data = path.read_bytes()
    if path.suffix == ".step":
        from parasurf.kernel import exchange

        assert data.rstrip().endswith(b"END-ISO-10303-21;"), path
        entries = exchange.read_step(str(path))
        assert entries and all(e.props.area > 0 for e in entries), path
    elif path.suffix == ".stl":
        from parasurf.io.mesh import read_stl_binary

        triangles, _ = read_stl_binary(data)
        assert len(triangles) > 0, path
    elif path.suffix == ".png":
        assert data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(b"IEND\xaeB`\x82"), path
    elif path.name == "report.json":
        report = json.loads(data)
        for part in report["parts"]:
            for rel in list(part["files"].values()) + list(part["pictures"].values()):
                assert (path.parent / rel).is_file(), rel
    elif path.name == "report.html":
        assert data.rstrip().endswith(b"</html>"), path
    elif path.suffix == ".svg":      # flat patterns of developable parts
        assert data.rstrip().endswith(b"</svg>"), path
    elif path.suffix == ".dxf":
        assert data.split()[-1] == b"EOF", path
    else:
        assert path.name == outdir.LOCK_NAME, f"unexpected file {path}"


def _check_folder(out: Path) -> int:
    """Assert every file under a final name is complete; the number of temporary files left."""
    if not out.exists():
        return 0
    temporaries = set(_temporaries(out))
    for path in out.rglob("*"):
        if path.is_file() and path not in temporaries:
            _complete(path)
    return len(temporaries)


def _signal_outcome(sig: int, code: int, err: str) -> None:
    if sig == signal.SIGKILL:
        assert code == -signal.SIGKILL, (code, err)
        return
    # SIGTERM before main() set its handler (the interpreter starting) ends the process as usual.
    assert code in (outdir.EXIT_TERMINATED, -signal.SIGTERM, 0), (code, err)
    if code == outdir.EXIT_TERMINATED:
        assert err.strip().splitlines()[-1] == "parasurf: terminated (SIGTERM)" and "Traceback" not in err, err


def test_killed_builds_leave_no_partial_file(tmp_path):
    script = tmp_path / "two.py"
    script.write_text(SCRIPT)
    out = tmp_path / "out"
    kills, left_after_kills, cleaned = 0, 0, 0
    for sig, stage in STAGED:
        before = set(_temporaries(out)) if out.exists() else set()
        proc = _start(script, out, f"{stage}=60")
        deadline = time.monotonic() + 240
        while not (out.exists() and _reached(stage, out, before)):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, f"stage {stage} not reached"
            time.sleep(0.05)
        if stage != "locked":
            # This run took the lock and removed what the killed runs before it had left.
            cleaned += len(before)
            assert not before & set(_temporaries(out)), before
        code, err = _kill(proc, sig)
        kills += 1
        _signal_outcome(sig, code, err)
        left_after_kills += _check_folder(out)
    for sig, parts in EVENTS:
        proc = _start(script, out, None)
        _await_parts(proc, parts)
        if proc.poll() is not None:   # finished before the kill: nothing to kill
            proc.communicate()
            continue
        code, err = _kill(proc, sig)
        kills += 1
        _signal_outcome(sig, code, err)
        left_after_kills += _check_folder(out)
    stale = _temporaries(out)
    proc = _start(script, out, None)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    files_left = _check_folder(out)
    report = json.loads((out / "report.json").read_text())
    print(f"\nfault injection: {kills} kills ({len(STAGED)} at pause stages, the rest at progress events), "
          f"{left_after_kills} temporary file(s) seen after the kills, {cleaned} removed by a later run, "
          f"{len(stale)} before the final run, {files_left} left after it; partial files under a final name: 0")
    assert kills >= len(STAGED) + 4
    assert files_left == 0 and _temporaries(out) == []
    assert [p["status"] for p in report["parts"]] == ["passed", "passed"]
    # SIGKILL during a write leaves a temporary file; a later run removes it
    assert left_after_kills > 0 and cleaned > 0
