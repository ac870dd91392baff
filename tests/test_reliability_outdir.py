"""One writer per output folder, stale temporaries, SIGTERM and a full disk (issue 12).

The lock is tested with real concurrent ``parasurf build`` processes; a fault-injection pause
(``PARASURF_FAULT_PAUSE``, see :func:`parasurf.io.atomic.pause_at`) holds a run at a known
stage so that the other process meets it there.
"""
from __future__ import annotations

import fcntl
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from _folders import locked_by_other  # shared with the other child-process tests
from parasurf.app import outdir, pipeline
from parasurf.errors import UserError
from parasurf.io import atomic

CONSOLE = Path(sys.executable).with_name("parasurf")

SPHERE_SCRIPT = """\
import parasurf as ps
PARTS = [ps.Part("p", ps.Sphere({r}), description="a sphere of radius {r}")]
"""


def _sphere_script(folder: Path, name: str, r: float) -> Path:
    path = folder / f"{name}.py"
    path.write_text(SPHERE_SCRIPT.format(r=r))
    return path


def _build(script: Path, out: Path, *extra, env=None) -> subprocess.Popen:
    environ = dict(os.environ, **(env or {}))
    return subprocess.Popen([str(CONSOLE), "build", str(script), "-o", str(out), "--jobs", "1", "--no-pictures",
                             *extra], cwd=script.parent, env=environ, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _finish(proc: subprocess.Popen, timeout=300) -> tuple[int, str, str]:
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    return proc.returncode, out, err


def _wait_for(predicate, proc: subprocess.Popen, timeout=120.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        assert proc.poll() is None, f"the run ended first: {proc.communicate()}"
        assert time.monotonic() < deadline, "timed out waiting"
        time.sleep(0.05)


def _step_radius(path: Path) -> float:
    """The radius of the SPHERICAL_SURFACEs of a STEP file (read as text, independently of parasurf)."""
    found = {float(r) for r in re.findall(rb"SPHERICAL_SURFACE\('[^']*',#\d+,([0-9.Ee+-]+)\)", path.read_bytes())}
    assert len(found) == 1, found   # the sphere may be split into faces: one radius
    return found.pop()


def test_second_build_into_a_busy_folder_says_it_is_in_use(tmp_path):
    out = tmp_path / "out"
    first = _build(_sphere_script(tmp_path, "one", 1.0), out, env={atomic.PAUSE_VARIABLE: "locked=8"})
    _wait_for(lambda: locked_by_other(out), first)
    code, stdout, stderr = _finish(_build(_sphere_script(tmp_path, "two", 2.0), out,
                                          env={"PARASURF_LOCK_WAIT": "1"}))
    assert code == 2 and stdout == ""
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    assert "the output folder is in use by another parasurf run" in lines[0]
    # the wait the run made is in its own words ("waited 1 s"): no clock read here
    assert f"pid {first.pid}" in lines[0] and "waited 1 s" in lines[0]
    code, _, stderr = _finish(first)
    assert code == 0, stderr
    report = json.loads((out / "report.json").read_text())
    assert report["parts"][0]["description"] == "a sphere of radius 1.0"
    assert _step_radius(out / "p.step") == 1.0


def test_two_concurrent_builds_take_turns_and_the_report_matches_the_files(tmp_path):
    # Both write part "p", of radius 1 and 2: whichever wrote report.json last, its files are beside it.
    out = tmp_path / "out"
    env = {"PARASURF_LOCK_WAIT": "300"}
    runs = [_build(_sphere_script(tmp_path, f"r{r}", r), out, env=env) for r in (1.0, 2.0)]
    results = [_finish(run) for run in runs]
    assert [code for code, _, _ in results] == [0, 0], results
    report = json.loads((out / "report.json").read_text())
    (part,) = report["parts"]
    r = float(part["description"].rsplit(" ", 1)[1])
    assert _step_radius(out / part["files"]["step"]) == r
    assert part["exports"]["step"]["bytes"] == (out / "p.step").stat().st_size
    assert part["exports"]["stl"]["bytes"] == (out / "p.stl").stat().st_size
    assert part["volume_brep"] == pytest.approx(4 / 3 * math.pi * r**3, rel=1e-9)
    assert not [p for p in out.rglob("*") if atomic.is_temporary(p.name)]


def test_claimed_waits_then_refuses_in_this_process_too(tmp_path):
    # flock locks belong to open files: a second claim in the same process is refused as well.
    with outdir.claimed(tmp_path):
        with pytest.raises(UserError, match="in use by another parasurf run \\(pid \\d+, since .*waited 0.2 s"):
            with outdir.claimed(tmp_path, wait=0.2):
                pass
    with outdir.claimed(tmp_path, wait=0):
        pass  # released at the end of the first


def test_a_file_system_without_locks_runs_unguarded(tmp_path, monkeypatch):
    import errno

    def no_locks(fd, op):
        raise OSError(errno.ENOLCK, os.strerror(errno.ENOLCK))

    monkeypatch.setattr(fcntl, "flock", no_locks)
    stale = _temporary(tmp_path, ".p.step.abcd1234.part", 60)
    with outdir.claimed(tmp_path, wait=0) as removed:
        assert removed == []          # whether a writer holds it cannot be told: it stays
    assert stale.exists()


def test_lock_wait_from_the_environment_is_checked(tmp_path, monkeypatch):
    monkeypatch.setenv("PARASURF_LOCK_WAIT", "soon")
    with pytest.raises(UserError, match="PARASURF_LOCK_WAIT: expected a number of seconds"):
        with outdir.claimed(tmp_path):
            pass


# ---------------------------------------------------------------------------
# stale temporary files
# ---------------------------------------------------------------------------
def _temporary(folder: Path, name: str, age: float) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_bytes(b"half a file")
    past = time.time() - age
    os.utime(path, (past, past))
    return path


def test_stale_temporaries_go_live_ones_stay(tmp_path):
    stale = [_temporary(tmp_path, ".p.step.abcd1234.part", 60),
             _temporary(tmp_path / "pictures", ".p-surface.png.zz_9x8y7.part", 60)]
    other = [_temporary(tmp_path, ".p.step.abcd1234.tmp", 60),       # not the naming pattern
             _temporary(tmp_path, "p.step.abcd1234.part", 60),        # not hidden: not ours
             _temporary(tmp_path, ".notes.txt", 60)]
    live = _temporary(tmp_path, ".q.step.live0000.part", 60)
    # A writer in another process holds the lock of `live` while it writes it.
    holder = subprocess.Popen([sys.executable, "-c", "import fcntl, os, sys, time; "
                               "fd = os.open(sys.argv[1], os.O_RDONLY); fcntl.flock(fd, fcntl.LOCK_EX); "
                               "print('held', flush=True); time.sleep(60)", str(live)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with outdir.claimed(tmp_path) as removed:
            assert sorted(removed) == sorted(stale)
        assert live.exists() and all(p.exists() for p in other) and not any(p.exists() for p in stale)
    finally:
        holder.kill()
        holder.wait()
    with outdir.claimed(tmp_path) as removed:   # the writer died: its file is now stale
        assert removed == [live]


def test_a_temporary_newer_than_the_run_is_left(tmp_path):
    fresh = _temporary(tmp_path, ".p.step.abcd1234.part", -30)   # changed "after" the run started
    with outdir.claimed(tmp_path) as removed:
        assert removed == []
    assert fresh.exists()


def test_atomic_write_holds_its_temporary_locked(tmp_path):
    seen = {}

    def produce(tmp):
        seen["name"] = Path(tmp).name
        seen["held"] = atomic._held(tmp)
        Path(tmp).write_bytes(b"x")

    atomic.atomic_write(tmp_path / "f.bin", produce)
    assert atomic.is_temporary(seen["name"]) and seen["held"] is True
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]


# ---------------------------------------------------------------------------
# SIGTERM
# ---------------------------------------------------------------------------
def test_sigterm_cleans_up_and_exits_143(tmp_path):
    out = tmp_path / "out"
    proc = _build(_sphere_script(tmp_path, "one", 1.0), out, env={atomic.PAUSE_VARIABLE: "written=30"})
    _wait_for(lambda: any(atomic.is_temporary(p.name) for p in out.glob(".*")), proc)
    proc.send_signal(signal.SIGTERM)
    code, stdout, stderr = _finish(proc, timeout=60)
    assert code == outdir.EXIT_TERMINATED == 143
    assert stderr.strip().splitlines() == ["parasurf: terminated (SIGTERM)"], stderr
    assert sorted(p.name for p in out.iterdir()) == [outdir.LOCK_NAME]   # no temporary, no partial file


def test_sigterm_handler_is_restored_after_main(monkeypatch):
    from parasurf.app import cli

    before = signal.getsignal(signal.SIGTERM)
    assert cli.main(["frobnicate"]) == 2
    assert signal.getsignal(signal.SIGTERM) is before


# ---------------------------------------------------------------------------
# a full disk
# ---------------------------------------------------------------------------
def _tmpfs(folder: Path, size: str) -> bool:
    """Mount a tiny tmpfs on ``folder`` (root only); False where that is not possible."""
    folder.mkdir()
    if os.geteuid() != 0:
        return False
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)],
                         capture_output=True, text=True)
    return res.returncode == 0


@pytest.mark.parametrize("size, failing", [("12k", "p.step"), ("20k", "p.stl")])
def test_full_disk_is_exit_2_with_the_os_words(tmp_path, size, failing):
    # 12k: the lock file takes a page, the 8 kB STEP file does not fit; 20k: the STEP file fits,
    # OpenCascade's STL writer then fails (it only says it failed; the file system is full).
    disk = tmp_path / "disk"
    if not _tmpfs(disk, size):
        pytest.skip("needs root to mount a tiny tmpfs (the in-process test below covers the rule)")
    try:
        script = tmp_path / "cyl.py"
        script.write_text("import parasurf as ps\nPARTS = [ps.Part('p', ps.Revolution("
                          "ps.Line([0, 1, 0], [6, 1, 0])), description='Fig. 6-1')]\n")
        code, stdout, stderr = _finish(_build(script, disk / "out"))
        assert code == 2, stderr
        lines = stderr.strip().splitlines()
        assert lines == [f"parasurf: error: {disk / 'out'}: cannot write (No space left on device, "
                         f"{disk / 'out' / failing})"], stderr
        names = sorted(p.name for p in (disk / "out").iterdir())
        assert not [n for n in names if atomic.is_temporary(n)] and failing not in names
        assert "report.json" not in names
    finally:
        subprocess.run(["umount", str(disk)], check=False)


def test_no_space_from_an_export_stops_the_run(tmp_path, monkeypatch):
    # The stages are skipped (a B-rep stand-in); the STEP export meets a full disk.
    monkeypatch.setattr(pipeline, "_run_stages", lambda work: setattr(work, "built", object()))

    def full(fmt, part, built, path, unit):
        def produce(tmp):
            raise OSError(28, os.strerror(28))

        atomic.atomic_write(path, produce)

    monkeypatch.setattr(pipeline, "_export", full)
    script = _sphere_script(tmp_path, "one", 1.0)
    with pytest.raises(UserError, match=r"cannot write \(No space left on device, .*p\.step\)"):
        pipeline.run([script], tmp_path / "out", pictures=False)
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [outdir.LOCK_NAME]


def test_a_writer_failing_on_a_full_file_system_is_no_space(tmp_path, monkeypatch):
    # OCCT's writers say only that they failed: with (almost) no room left, that is the reason.
    class Full:
        f_bavail, f_frsize = 3, 4096

    monkeypatch.setattr(os, "statvfs", lambda folder: Full)

    def produce(tmp):
        raise RuntimeError("StlAPI_Writer: write failed")

    with pytest.raises(atomic.NoSpace) as err:
        atomic.atomic_write(tmp_path / "m.stl", produce)
    assert err.value.strerror == os.strerror(28) and err.value.filename == str(tmp_path / "m.stl")
    assert isinstance(err.value.__cause__, RuntimeError)
    assert list(tmp_path.iterdir()) == []
