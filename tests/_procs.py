"""Helpers shared by the tests that watch child processes come and go (by /proc)."""
from __future__ import annotations

import time


def runs(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def gone(pid: int, settle: float = 10.0) -> bool:
    """Whether process ``pid`` has ended, waiting up to ``settle`` s for a killed one to go."""
    deadline = time.monotonic() + settle
    while runs(pid):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.01)
    return True


def parent_of(pid: int) -> int:
    """The parent pid of process ``pid``."""
    with open(f"/proc/{pid}/stat") as f:
        return int(f.read().rsplit(")", 1)[1].split()[1])
