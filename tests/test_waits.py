"""A signal another thread took ends a sliced wait in time (parasurf/_waits.py)."""
from __future__ import annotations

import subprocess
import sys

import pytest

# The main thread and the timer block SIGTERM, so the kernel gives the timer's process-directed
# SIGTERM to the one thread that does not (as it may give it to one of numpy's OpenBLAS threads):
# Python then runs the handler in the main thread only between bytecodes. A wait of 4 s in one
# call ends after 4 s; sliced, it ends within a slice of the signal (sent at 0.3 s).
_WAIT = r"""
import os, signal, sys, threading, time
from multiprocessing import Pipe
sys.path.insert(0, "tests")
from parasurf import _waits
from parasurf.kernel import forked

class Stop(BaseException):
    pass

def stop(signum, frame):
    raise Stop()

def sleep_on():
    while True:
        time.sleep(1.0)

signal.signal(signal.SIGTERM, stop)
# a thread that takes signals (as numpy's do), started before the main thread blocks SIGTERM ...
threading.Thread(target=sleep_on, daemon=True).start()
signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
# ... and the sender, started after: it blocks SIGTERM too (a new thread takes its creator's mask)
threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGTERM)).start()
mine, theirs = Pipe()
started = time.monotonic()
try:
    if sys.argv[1] == "plain":
        mine.poll(4.0)
    elif sys.argv[1] == "sliced":
        _waits.sliced(mine.poll, 4.0)
    else:
        from test_forked import job_sleep
        forked.start(job_sleep, 60.0).result(4.0)
    print("not stopped", round(time.monotonic() - started, 2))
except Stop:
    print("stopped", round(time.monotonic() - started, 2))
"""


def _run(mode: str) -> tuple[str, float]:
    done = subprocess.run([sys.executable, "-c", _WAIT, mode], capture_output=True, text=True, timeout=120,
                          check=True)
    word, seconds = done.stdout.split()[-2:]
    return word, float(seconds)


@pytest.mark.parametrize("mode", ["sliced", "job"])
def test_a_signal_taken_by_another_thread_ends_the_wait_within_a_slice(mode):
    word, seconds = _run(mode)
    assert word == "stopped" and seconds < 2.0


def test_the_plain_wait_does_not_see_it_in_time():
    # what the slices are for: the same wait in one call sleeps on (it can fail)
    word, seconds = _run("plain")
    assert seconds >= 3.9
