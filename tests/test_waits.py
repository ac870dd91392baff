"""A signal another thread took ends a sliced wait before the wait is over (parasurf/_waits.py).

The main thread and the sender block SIGTERM, so the kernel gives the sender's process-directed
SIGTERM to the one thread that does not (as it may give it to one of numpy's OpenBLAS threads).
Python then runs the handler in the main thread only between bytecodes. What is waited for (a
message on a pipe, a job's answer) comes about 2 s after the signal; the handler says whether it
had come. Sliced, the handler runs while it has not (the wait was cut short); a plain single wait
is not interrupted, so the handler runs only once it has. No clock is read by the test.
"""
from __future__ import annotations

import subprocess
import sys

import pytest

_WAIT = r"""
import os, signal, sys, threading, time
from multiprocessing import Pipe
sys.path.insert(0, "tests")
from parasurf import _waits
from parasurf.kernel import forked
from test_forked import job_sleep

class Stop(BaseException):
    pass

mode = sys.argv[1]
mine, theirs = Pipe()
job = None

def stop(signum, frame):
    waiting = job._answer is not None or job._conn.poll(0) if mode == "job" else mine.poll(0)
    print("came" if waiting else "not-yet", flush=True)
    raise Stop()

def sleep_on():
    while True:
        time.sleep(1.0)

def signal_then_wake():
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(2.0)
    theirs.send("wake")

signal.signal(signal.SIGTERM, stop)
# a thread that takes signals (as numpy's do), started before the main thread blocks SIGTERM ...
threading.Thread(target=sleep_on, daemon=True).start()
signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
if mode == "job":
    job = forked.start(job_sleep, 2.3)       # its answer is what is waited for
    job.pid                                  # the helper's first message read: only the answer is left
# ... and the sender, started after: it blocks SIGTERM too (a new thread takes its creator's mask)
threading.Timer(0.3, signal_then_wake).start()
try:
    if mode == "plain":
        mine.poll(60.0)
    elif mode == "sliced":
        _waits.sliced(mine.poll, 60.0)
    else:
        job.result(60.0)
    print("not-stopped", flush=True)
except Stop:
    print("stopped", flush=True)
"""


def _run(mode: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", _WAIT, mode], capture_output=True, text=True, timeout=120,
                          check=True)
    return done.stdout.split()


@pytest.mark.parametrize("mode", ["sliced", "job"])
def test_a_signal_taken_by_another_thread_ends_the_wait_inside_it(mode):
    assert _run(mode) == ["not-yet", "stopped"]


def test_the_plain_wait_does_not_see_it_in_time():
    # what the slices are for: the same wait in one call sleeps on until what it waits for comes
    assert _run("plain") == ["came", "stopped"]
