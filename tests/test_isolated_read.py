"""Tests of parasurf.kernel.isolated_read: STEP files read behind a text check, in a child process.

A good file must come back as the in-process reader gives it; a damaged one (dangling or
duplicated entity id, overflowing number) is refused by the text check before any child is
started; a reader that hangs, crashes or runs out of memory is one KernelError and the parent
lives on. The damaged files are parasurf's own good file with one record edited here by a
regular expression; the hangs and crashes are readers monkeypatched into the forked child.
"""
from __future__ import annotations

import dataclasses
import os
import re
import signal
import sys
import tempfile
import time
from pathlib import Path

import build123d as bd
import pytest

from parasurf.errors import KernelError
from parasurf.io import export
from parasurf.kernel import exchange, isolated_read, topo
from parasurf.kernel.props import props

ITEMS = [("bracket", bd.Box(10, 10, 10), (0.1, 0.5, 0.9)),
         ("ball", bd.Pos(30, 0, 0) * bd.Solid.make_sphere(5), (1.0, 0.0, 0.25)),
         ("ring", bd.Pos(-60, 0, 0) * bd.Solid.make_torus(20, 3))]


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> Path:
    """A STEP file written (and verified) by parasurf: a box, a sphere and a torus, named and coloured."""
    path = tmp_path_factory.mktemp("isolated") / "three.stp"
    export.export_step(ITEMS, path)
    return path


@pytest.fixture
def no_child(monkeypatch):
    """Any attempt to start the reader process fails the test."""
    def refuse(*args, **kwargs):
        raise AssertionError("a child process was started for a file the text check should refuse")
    monkeypatch.setattr(isolated_read, "_run_child", refuse)


@pytest.fixture
def private_tmp(tmp_path, monkeypatch) -> Path:
    """``tempfile.gettempdir()`` redirected to an empty folder of this test's own."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    assert tempfile.gettempdir() == str(folder)
    return folder


def edited(good: Path, tmp_path: Path, pattern: bytes, replacement: bytes) -> Path:
    """``good`` with the first match of ``pattern`` replaced (the test fails when there is none)."""
    text, count = re.subn(pattern, replacement, good.read_bytes(), count=1)
    assert count == 1, pattern
    path = tmp_path / "edited.stp"
    path.write_bytes(text)
    return path


def fields(entry: exchange.ReadEntry) -> dict:
    """Every field of an entry but the shape."""
    return dataclasses.asdict(dataclasses.replace(entry, shape=None))


# --------------------------------------------------------------------------- a good file

def test_good_file_reads_as_in_process(good):
    here, there = exchange.read_step(str(good)), exchange.read_step_isolated(str(good))
    assert [e.name for e in there] == ["bracket", "ball", "ring"] == [e.name for e in here]
    for a, b in zip(here, there):
        assert fields(b) == fields(a)  # names, colours, props, solids, file properties: to the bit
        assert b.props.volume == pytest.approx(a.props.volume, rel=1e-12)
        assert b.props.area == pytest.approx(a.props.area, rel=1e-12)
        assert len(topo.faces(b.shape)) == len(topo.faces(a.shape))
        again = props(b.shape)  # the rebuilt shape measures as the one read in-process
        assert again.volume == pytest.approx(a.props.volume, rel=1e-12)
        assert again.area == pytest.approx(a.props.area, rel=1e-12)


def test_strings_and_comments_are_not_read_as_entities(good, tmp_path, no_child):
    path = edited(good, tmp_path, rb"PRODUCT\('bracket'",
                  b"/* #424242 1.E999 don't */ PRODUCT('bracket #99999 = 1.E999 it''s'")
    isolated_read.check_step_text(str(path))


def test_kernel_errors_of_the_child_come_back_as_they_are(good, tmp_path):
    header = good.read_bytes().split(b"DATA;")[0]
    path = tmp_path / "point.stp"
    path.write_bytes(header + b"DATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\nEND-ISO-10303-21;\n")
    with pytest.raises(KernelError, match=r"STEPCAFControl_Reader.Transfer: nothing translated"):
        exchange.read_step_isolated(str(path))


# --------------------------------------------------------------------------- refused by the text

def test_dangling_reference_is_refused_naming_the_entity(good, tmp_path, no_child):
    point = re.search(rb"#(\d+) = CARTESIAN_POINT", good.read_bytes()).group(1)
    path = edited(good, tmp_path, rb"#%s = CARTESIAN_POINT" % point, b"#999999 = CARTESIAN_POINT")
    with pytest.raises(KernelError, match=rf"read STEP: edited.stp: #{int(point)} is referenced by #\d+ but never defined"):
        exchange.read_step_isolated(str(path))


def test_duplicated_id_is_refused_naming_the_entity(good, tmp_path, no_child):
    path = edited(good, tmp_path, rb"#(\d+) = CARTESIAN_POINT", b"#1 = CARTESIAN_POINT")
    with pytest.raises(KernelError, match=r"edited.stp: #1 is defined twice"):
        exchange.read_step_isolated(str(path))


def test_overflowing_number_is_refused_naming_the_entity(good, tmp_path, no_child):
    number = re.search(rb"#(\d+) = CARTESIAN_POINT\('',\(([^,]+)", good.read_bytes())
    path = edited(good, tmp_path, rb"(#%s = CARTESIAN_POINT\('',\()[^,]+" % number.group(1), rb"\g<1>-1.5E999")
    with pytest.raises(KernelError, match=rf"#{int(number.group(1))} holds the number -1.5E999 which overflows a double"):
        exchange.read_step_isolated(str(path))


def test_overflowing_integer_and_missing_data_are_refused(good, tmp_path, no_child):
    path = edited(good, tmp_path, rb"#(\d+) = CARTESIAN_POINT", b"#99999999999 = CARTESIAN_POINT")
    with pytest.raises(KernelError, match=r"entity id #99999999999 is beyond OCCT's 32-bit integer range"):
        exchange.read_step_isolated(str(path))
    path.write_bytes(b"ISO-10303-21;\nHEADER;\nENDSEC;\nEND-ISO-10303-21;\n")
    with pytest.raises(KernelError, match=r"no DATA section"):
        exchange.read_step_isolated(str(path))


# --------------------------------------------------------------------------- a child that fails

def _hanging_reader(monkeypatch, pid_file: Path) -> None:
    """The child's reader writes its pid to ``pid_file`` and then hangs."""
    def hang(path):
        pid_file.write_text(str(os.getpid()))
        time.sleep(600)
    monkeypatch.setattr(exchange, "read_step", hang)


def _killed_and_reaped(pid_file: Path, private_tmp: Path) -> None:
    child = int(pid_file.read_text())
    assert child != os.getpid()
    with pytest.raises(ProcessLookupError):  # killed and reaped, not left reading
        os.kill(child, 0)
    assert list(private_tmp.iterdir()) == []   # and its folder removed


def test_hanging_reader_is_killed_at_the_time_limit(good, tmp_path, private_tmp, monkeypatch):
    pid_file = tmp_path / "child.pid"
    _hanging_reader(monkeypatch, pid_file)
    with pytest.raises(KernelError, match=r"three.stp: the reader took longer than 0.5 s and was killed"):
        exchange.read_step_isolated(str(good), timeout=0.5)
    _killed_and_reaped(pid_file, private_tmp)


def test_tiny_time_limit_on_a_real_file(good, private_tmp):
    with pytest.raises(KernelError, match=r"took longer than 0.001 s"):
        exchange.read_step_isolated(str(good), timeout=1e-3)
    assert not [p for p in os.listdir(tempfile.gettempdir()) if p.startswith(isolated_read.TEMP_PREFIX)]


def test_crashing_reader_names_the_signal_and_the_parent_lives(good, private_tmp, monkeypatch):
    def crash(path):
        os.kill(os.getpid(), signal.SIGSEGV)

    with monkeypatch.context() as patch:
        patch.setattr(exchange, "read_step", crash)
        with pytest.raises(KernelError, match=r"the reader crashed, killed by SIGSEGV \(limits 120 s, 4096 MB\)"):
            exchange.read_step_isolated(str(good))
    assert list(private_tmp.iterdir()) == []
    assert [e.name for e in exchange.read_step_isolated(str(good))] == ["bracket", "ball", "ring"]


def test_memory_cap_is_reported_with_its_limit(good, private_tmp, monkeypatch):
    def greedy(path):
        return bytearray(1024 * 1024 * 1024)

    monkeypatch.setattr(exchange, "read_step", greedy)
    with pytest.raises(KernelError, match=r"three.stp: the reader ran out of memory \(cap 64 MB\)"):
        exchange.read_step_isolated(str(good), memory_mb=64)
    assert list(private_tmp.iterdir()) == []


def test_limits_must_be_positive(good):
    with pytest.raises(ValueError, match="must be positive"):
        exchange.read_step_isolated(str(good), timeout=0)


def test_a_killed_readers_folder_is_swept_by_the_next_read(good, private_tmp):
    """A reader killed by SIGKILL leaves its temporary folder; the next read removes it (its pid is
    gone) and keeps the folder of a process that still runs (this one's)."""
    import subprocess

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = private_tmp / f"{isolated_read.TEMP_PREFIX}{dead.pid}-abc"
    stale.mkdir()
    (stale / "shapes.brep").write_bytes(b"left by a killed read")
    alive = private_tmp / f"{isolated_read.TEMP_PREFIX}{os.getpid()}-xyz"
    alive.mkdir()
    exchange.read_step_isolated(str(good))
    assert not stale.exists()
    assert alive.exists()


class _Stop(BaseException):
    """What the test's SIGTERM handler raises (as the command line's Terminated)."""


def test_a_signal_held_over_the_fork_stops_the_reader_too(good, tmp_path, private_tmp, monkeypatch):
    # SIGTERM arriving while the fork holds it back is delivered as it is let through, with the
    # child already running: the child must be killed before its folder is removed.
    import multiprocessing.context

    pid_file = tmp_path / "child.pid"
    _hanging_reader(monkeypatch, pid_file)
    start = multiprocessing.context.ForkProcess.start

    def start_then_signal(self):
        start(self)
        while not pid_file.exists():     # the child is reading
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGTERM)   # held back (blocked) until the fork's mask is lifted

    def stop(signum, frame):
        raise _Stop()
    monkeypatch.setattr(multiprocessing.context.ForkProcess, "start", start_then_signal)
    previous = signal.signal(signal.SIGTERM, stop)
    try:
        with pytest.raises(_Stop):
            exchange.read_step_isolated(str(good), timeout=60)
    finally:
        signal.signal(signal.SIGTERM, previous)
    _killed_and_reaped(pid_file, private_tmp)
