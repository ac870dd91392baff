"""Jobs in children of the helper process (parasurf/kernel/forked.py)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from _procs import gone, parent_of  # shared with the memo tests
from parasurf.kernel import forked, topo

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs fork")


def job_answer(x, y):
    return {"sum": x + y, "parent": os.getppid(), "pid": os.getpid()}


def job_sleep(seconds):
    time.sleep(seconds)
    return "woke"


def job_crash():
    os.kill(os.getpid(), signal.SIGSEGV)


def job_raise():
    raise RuntimeError("boom")


def job_volume(data):
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(forked.shape_from_bytes(data), g)
    return g.Mass()


def test_a_job_answers_from_a_child_of_the_helper_not_of_the_caller():
    job = forked.start(job_answer, 2, 3)
    kind, value = job.result(60.0)
    assert (kind, value["sum"]) == ("value", 5)
    helper = forked.helper_pid()
    assert value["parent"] == helper != os.getpid() and parent_of(helper) == os.getpid()
    again = forked.start(job_answer, 1, 1).result(60.0)[1]
    assert again["parent"] == helper and again["pid"] != value["pid"]     # one helper, a child per job


def test_a_shape_goes_to_the_job_exactly():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox

    box = BRepPrimAPI_MakeBox(1.5, 2.0, 3.25).Shape()
    assert forked.start(job_volume, forked.shape_bytes(box)).result(60.0) == ("value", 1.5 * 2.0 * 3.25)
    assert topo.count(forked.shape_from_bytes(forked.shape_bytes(box)), "face") == 6
    with pytest.raises(ValueError, match="no shape"):
        forked.shape_from_bytes(b"")


def test_a_dead_job_is_reported_with_its_signal_or_exit_code():
    assert forked.start(job_crash).result(60.0) == ("exit", -signal.SIGSEGV)
    assert forked.start(job_raise).result(60.0) == ("exit", 1)


def test_a_job_over_its_time_is_killed():
    job = forked.start(job_sleep, 60.0)
    assert job.result(0.2) == ("timeout", None)
    assert gone(job.pid) and not job.running
    with pytest.raises(RuntimeError, match="already"):
        job.result(1.0)


_EXITS = r"""
import sys
sys.path.insert(0, "tests")
from parasurf.kernel import forked
from test_forked import job_sleep
job = forked.start(job_sleep, 60.0)
print(forked.helper_pid(), job.pid, flush=True)
"""


def test_the_helper_and_its_jobs_end_with_the_caller():
    done = subprocess.run([sys.executable, "-c", _EXITS], capture_output=True, text=True, timeout=120, check=True,
                          cwd=os.path.dirname(os.path.dirname(__file__)))
    helper, job = (int(x) for x in done.stdout.split())
    assert gone(helper) and gone(job)


def test_a_forked_caller_starts_a_helper_of_its_own():
    forked.start(job_answer, 0, 0).result(60.0)
    mine = forked.helper_pid()
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            value = forked.start(job_answer, 0, 0).result(60.0)[1]
            os.write(write, f"{forked.helper_pid()} {value['parent']}".encode())
        finally:
            os._exit(0)
    os.close(write)
    theirs, parent = (int(x) for x in os.read(read, 100).split())
    os.waitpid(pid, 0)
    assert theirs == parent != mine and forked.helper_pid() == mine


_NO_PIDFD = r"""
import os, signal, sys
del os.pidfd_open                      # a system without process file descriptors: the helper polls
sys.path.insert(0, "tests")
from parasurf.kernel import forked
from test_forked import job_answer, job_crash, job_sleep
print(forked.start(job_answer, 4, 5).result(60.0)[1]["sum"], forked.start(job_crash).result(60.0)[1],
      forked.start(job_sleep, 60.0).result(0.2)[0], flush=True)
"""


def test_without_process_file_descriptors_the_helper_polls_its_jobs():
    done = subprocess.run([sys.executable, "-c", _NO_PIDFD], capture_output=True, text=True, timeout=120, check=True,
                          cwd=os.path.dirname(os.path.dirname(__file__)))
    assert done.stdout.split() == ["9", str(-signal.SIGSEGV), "timeout"]


_LOCKED = r"""
import fcntl, os, sys
sys.path.insert(0, "tests")
from parasurf.kernel import forked
from test_forked import job_answer
path = sys.argv[1]
held = os.open(path, os.O_RDWR | os.O_CREAT)
fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)       # a run's folder lock, taken before the first job
forked.start(job_answer, 1, 2).result(60.0)             # the helper is forked now, with the lock open
os.close(held)                                           # the run ends: its lock must go with it
again = os.open(path, os.O_RDWR)
try:
    fcntl.flock(again, fcntl.LOCK_EX | fcntl.LOCK_NB)
    taken = "taken"
except BlockingIOError:
    taken = "still held"
helper = forked.helper_pid()
fds = sorted(int(fd) for fd in os.listdir(f"/proc/{helper}/fd"))
print(taken, " ".join(f"{fd}=" + os.readlink(f"/proc/{helper}/fd/{fd}").split(":")[0] for fd in fds), flush=True)
"""


def test_the_helper_keeps_none_of_its_callers_files(tmp_path):
    # a lock the caller holds when the helper is forked is released when the caller closes it;
    # the helper has stdin on /dev/null, stdout and stderr, and else only its pipe to the caller
    # and its jobs' connections and process descriptors (sockets, anonymous inodes)
    done = subprocess.run([sys.executable, "-c", _LOCKED, str(tmp_path / "lock")], capture_output=True, text=True,
                          timeout=120, check=True, cwd=os.path.dirname(os.path.dirname(__file__)))
    words = done.stdout.split()
    assert words[0] == "taken"
    fds = dict(w.split("=", 1) for w in words[1:])
    assert fds["0"] == "/dev/null" and {"1", "2"} <= set(fds)
    assert {kind for fd, kind in fds.items() if int(fd) > 2} <= {"socket", "anon_inode"}
