"""Read a STEP file that may be damaged or hostile: a text check first, then OCCT in a child process.

OCCT's STEP reader trusts its input. An overflowing number (``1E999``) or an entity id defined
twice can keep it busy for minutes, a byte-flipped file can crash the whole process, and a
reference to an entity that is not in the file is only logged ("Unresolved Reference") and the
file passes. :func:`read_step_isolated` therefore

1. checks the Part 21 text in the parent (:func:`check_step_text`, regular expressions and
   numpy over the whole text, no loop per line): every ``#N=`` defined once, every ``#N``
   referenced in the DATA section defined, every number finite and every integer in OCCT's
   32-bit range; a refusal names the entity;
2. runs :func:`parasurf.kernel.exchange.read_step` in a forked child process with an address
   space cap (``RLIMIT_AS``) and a time limit. The child writes each shape with ``BinTools``
   and the rest of each entry (pickled, shape left out) into a private temporary folder; the
   parent rebuilds the shapes from it, so the entries are those of the in-process reader, every
   figure to the bit. A timeout, a crash (the signal is named), a MemoryError or the cap is one
   :class:`parasurf.errors.KernelError`; the child is killed on timeout and the folder is always
   removed.

Where the platform cannot fork, the file is read in-process after the text check.
"""
from __future__ import annotations

import contextlib
import dataclasses
import faulthandler
import multiprocessing
import os
import pickle
import re
import resource
import shutil
import signal
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from OCP.BinTools import BinTools
from OCP.TopoDS import TopoDS_Shape

from .._waits import sliced
from ..errors import KernelError

if TYPE_CHECKING:
    from .exchange import ReadEntry

__all__ = ["read_step_isolated", "check_step_text", "meanwhile", "READ_TIMEOUT", "READ_MEMORY_MB", "TEMP_PREFIX"]

#: seconds the child may take to read a file (the largest gallery files read in a few seconds)
READ_TIMEOUT = 120.0

#: MB of address space the child may add to what it inherits from the parent (``RLIMIT_AS``)
READ_MEMORY_MB = 4096

#: name prefix of the private temporary folder of one isolated read
TEMP_PREFIX = "parasurf-read-"

#: seconds the parent waits for a killed child to be reaped
_REAP_SECONDS = 5.0

#: the largest integer OCCT's STEP reader holds (``Standard_Integer``)
_INT_MAX = 2**31 - 1

_OPERATION = "read STEP"

#: the signals the child takes with their default action (held across the fork)
_QUIET = {signal.SIGTERM, signal.SIGINT}

#: a Part 21 string (quotes doubled inside), and a string or a comment
_STRING = re.compile(rb"'[^']*(?:''[^']*)*'")
_STRING_OR_COMMENT = re.compile(rb"('[^']*(?:''[^']*)*')|/\*.*?\*/", re.S)
#: the start of the DATA section
_DATA = re.compile(rb"(?<![A-Za-z0-9_])DATA\s*(?:\([^)]*\))?\s*;")
#: an instance name where it is defined, and anywhere (a definition or a reference)
_DEFINITION_ID = re.compile(rb"#(\d+)\s*=")
_REFERENCE = re.compile(rb"#(\d+)")
#: a number that may not fit a double: an exponent of three digits or more, or 300 digits or more
_BIG_REAL = re.compile(rb"(?<![\w.#+-])[+-]?(?:\d+\.?\d*[Ee][+-]?\d{3,}|\d{300,}\.?\d*(?:[Ee][+-]?\d+)?)")
#: an integer of ten digits or more (one that may not fit OCCT's 32-bit integer)
_BIG_INTEGER = re.compile(rb"(?<![\w.#+-])[+-]?\d{10,}(?![\d.Ee])")
#: the definition opening an instance record (after the ";" of the one before)
_DEFINITION = re.compile(rb"\s*#(\d+)\s*=")


def _refuse(path: str, what: str) -> KernelError:
    return KernelError(_OPERATION, f"{Path(path).name}: {what}")


def _bare(text: bytes) -> bytes:
    """``text`` with every string emptied and every comment removed (a ``/*`` in a string is kept as text)."""
    if b"/*" not in text:
        return _STRING.sub(b"''", text)
    return _STRING_OR_COMMENT.sub(lambda m: b"''" if m.group(1) else b" ", text)


def _owner(data: bytes, position: int) -> str:
    """The instance (``#N``) whose record holds ``position`` of the DATA text, or "the DATA section"."""
    m = _DEFINITION.match(data, data.rfind(b";", 0, position) + 1)
    return f"#{int(m.group(1))}" if m else "the DATA section"


def _ids(path: str, names: list[bytes]) -> np.ndarray:
    """The entity ids ``names`` (digits) as integers, or a refusal of one beyond OCCT's integer range."""
    digits = np.array(names, dtype=bytes)
    wide = np.flatnonzero(np.char.str_len(digits) > 10)
    ids = np.zeros(digits.size, dtype=np.int64)
    if not wide.size:
        ids = digits.astype(np.int64)
        wide = np.flatnonzero(ids > _INT_MAX)
    if wide.size:
        raise _refuse(path, f"entity id #{digits[wide[0]].decode()} is beyond OCCT's 32-bit integer range")
    return ids


def _check_ids(path: str, data: bytes) -> None:
    """Every instance defined once and every reference defined (a refusal names the first offender)."""
    definitions = _DEFINITION_ID.findall(data)
    if not definitions:
        raise _refuse(path, "the DATA section defines no entity")
    defined, counts = np.unique(_ids(path, definitions), return_counts=True)
    repeated = np.flatnonzero(counts > 1)
    if repeated.size:
        first = repeated[0]
        more = f" (and {repeated.size - 1} more id(s) defined more than once)" if repeated.size > 1 else ""
        raise _refuse(path, f"#{defined[first]} is defined {_times(int(counts[first]))}{more}")
    missing = np.setdiff1d(_ids(path, _REFERENCE.findall(data)), defined)
    if missing.size:
        first = int(missing[0])
        where = re.search(rb"#%d(?!\d)(?!\s*=)" % first, data)
        by = f" by {_owner(data, where.start())}" if where else ""
        more = f" (and {missing.size - 1} more undefined id(s))" if missing.size > 1 else ""
        raise _refuse(path, f"#{first} is referenced{by} but never defined{more}")


def _times(count: int) -> str:
    return {2: "twice", 3: "three times"}.get(count, f"{count} times")


def _check_numbers(path: str, data: bytes) -> None:
    """Every real finite as a double and every integer within OCCT's 32-bit range."""
    reals = _BIG_REAL.findall(data)
    if reals:
        values = np.array(reals, dtype=bytes).astype(np.float64)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            token = reals[bad[0]]
            where = _owner(data, data.find(token))
            raise _refuse(path, f"{where} holds the number {token[:40].decode()} which overflows a double")
    integers = _BIG_INTEGER.findall(data)
    if integers:
        values = np.abs(np.array(integers, dtype=bytes).astype(np.float64))
        bad = np.flatnonzero(values > _INT_MAX)
        if bad.size:
            token = integers[bad[0]]
            where = _owner(data, data.find(token))
            raise _refuse(path, f"{where} holds the integer {token[:40].decode()} beyond OCCT's 32-bit range")


def check_step_text(path: str, text: bytes | None = None) -> None:
    """Refuse a STEP file whose Part 21 text OCCT would read wrongly, slowly or not at all.

    Parameters
    ----------
    path : str
        The file (read when ``text`` is None; named in the messages).
    text : bytes, optional
        Its contents, when already in memory.

    Raises
    ------
    KernelError
        No DATA section; an entity id defined more than once ("#12 is defined twice"); an id
        referenced but never defined ("#136 is referenced by #140 but never defined"); a number
        that overflows a double or an integer beyond 32 bits (the entity holding it is named).
    """
    bare = _bare(Path(path).read_bytes() if text is None else text)
    start = _DATA.search(bare)
    if start is None:
        raise _refuse(path, "no DATA section: not a STEP Part 21 file")
    data = bare[start.end():]
    _check_ids(path, data)
    _check_numbers(path, data)


# --------------------------------------------------------------------------- the child process

def _address_space_limit(memory_mb: int) -> int:
    """Bytes of address space for the child: what it inherits (``VmSize``, 0 without /proc) plus ``memory_mb``."""
    try:
        status = Path("/proc/self/status").read_text()
    except OSError:
        status = ""
    inherited = re.search(r"VmSize:\s*(\d+)\s*kB", status)
    return (int(inherited.group(1)) * 1024 if inherited else 0) + int(memory_mb) * 1024 * 1024


def _cap_memory(memory_mb: int) -> None:
    limit = _address_space_limit(memory_mb)
    _, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))  # a crash leaves no core file


def _outcome(path: str, folder: Path) -> tuple:
    """Read ``path`` and write the shapes into ``folder``: ("ok", entries without shapes) or what failed."""
    from . import exchange  # here, not at the top: exchange re-exports this module

    try:
        entries = exchange.read_step(path)
        for index, entry in enumerate(entries):
            if not BinTools.Write_s(entry.shape, str(folder / f"{index}.bin")):
                return ("error", f"BinTools.Write_s could not write shape {index}")
        return ("ok", [dataclasses.replace(entry, shape=None) for entry in entries])
    except MemoryError:
        return ("memory", "")
    except KernelError as exc:
        return ("kernel", (exc.operation, exc.kernel_message))
    except Exception as exc:  # noqa: BLE001 - the parent reports it
        return ("error", f"{type(exc).__name__}: {exc}")


def _child(path: str, folder: str, memory_mb: int) -> None:
    """The child's work: cap the memory, read, leave the outcome in ``folder``/outcome.pickle."""
    faulthandler.disable()  # a crash is the parent's one-line report, not a traceback dump here
    # the parent's SIGTERM / Ctrl-C handlers are the parent's: a signal to the process group ends
    # the child quietly, and the parent reports the run as terminated
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _QUIET)  # blocked across the fork by _run_child
    _cap_memory(memory_mb)
    try:
        outcome = _outcome(path, Path(folder))
        data = pickle.dumps(outcome)
    except MemoryError:
        data = pickle.dumps(("memory", ""))
    partial = Path(folder) / "outcome.partial"
    partial.write_bytes(data)
    partial.rename(Path(folder) / "outcome.pickle")  # whole or absent


def _limits(timeout: float, memory_mb: int) -> str:
    return f"limits {timeout:g} s, {memory_mb} MB"


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def _rebuilt(path: str, folder: Path, exitcode: int | None, timeout: float, memory_mb: int) -> list[ReadEntry]:
    """The entries the child left in ``folder``, shapes rebuilt, or the KernelError saying what happened."""
    name = Path(path).name
    if exitcode is None:
        raise KernelError(_OPERATION, f"{name}: the reader took longer than {timeout:g} s and was killed")
    if exitcode < 0:
        raise KernelError(_OPERATION, f"{name}: the reader crashed, killed by {_signal_name(-exitcode)} "
                                      f"({_limits(timeout, memory_mb)})")
    outcome_file = folder / "outcome.pickle"
    if not outcome_file.is_file():
        raise KernelError(_OPERATION, f"{name}: the reader exited with code {exitcode} and no result "
                                      f"({_limits(timeout, memory_mb)})")
    kind, detail = pickle.loads(outcome_file.read_bytes())
    if kind == "memory":
        raise KernelError(_OPERATION, f"{name}: the reader ran out of memory (cap {memory_mb} MB)")
    if kind == "kernel":
        raise KernelError(*detail)
    if kind != "ok":
        raise KernelError(_OPERATION, f"{name}: {detail}")
    entries = []
    for index, entry in enumerate(detail):
        shape = TopoDS_Shape()
        if not BinTools.Read_s(shape, str(folder / f"{index}.bin")) or shape.IsNull():
            raise KernelError("BinTools.Read_s", f"{name}: shape {index} did not come back from the reader")
        entries.append(dataclasses.replace(entry, shape=shape))
    return entries


#: work handed to the next read's parent while its child reads (:func:`meanwhile`), per thread
_waiting = threading.local()


@contextlib.contextmanager
def meanwhile(work: Callable[[], None]) -> Iterator[None]:
    """Inside the block, the next isolated read runs ``work()`` in this process while its child reads.

    The parent of a read otherwise only waits (0.3-0.5 s for a small part's STEP file, its
    accurate measures included): the pipeline writes the part's STL there. ``work`` runs at most
    once, after the child has started and before the wait, which keeps its time limit counted
    from the child's start; whether it ran is for ``work`` to record. An exception from ``work``
    stops the read (the child is killed) and propagates: ``work`` catches what it means to report.
    """
    before = getattr(_waiting, "work", None)
    _waiting.work = work
    try:
        yield
    finally:
        _waiting.work = before


def _take_meanwhile() -> Callable[[], None] | None:
    work = getattr(_waiting, "work", None)
    _waiting.work = None
    return work


def _run_child(context, path: str, folder: Path, timeout: float, memory_mb: int) -> int | None:
    """Fork the reader, wait up to ``timeout`` s from its start (doing the :func:`meanwhile` work
    first); its exit code, or None when it was killed on time-out."""
    from .exchange import _LOCK  # held across the fork: the child's copy is then in a known state

    process = context.Process(target=_child, args=(path, str(folder), memory_mb), daemon=True)
    try:
        with _LOCK:
            # no SIGTERM / SIGINT between the fork and the child's own handlers: held until then (a
            # signal that came meanwhile is delivered on unblocking, here, with the child running)
            blocked = signal.pthread_sigmask(signal.SIG_BLOCK, _QUIET)
            try:
                process.start()
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        started = time.monotonic()
        work = _take_meanwhile()
        if work is not None:
            work()
        def ended(t: float | None) -> bool:
            process.join(t)
            return process.exitcode is not None

        # in slices: a SIGTERM that one of numpy's threads took is handled within one (parasurf/_waits.py)
        sliced(ended, max(0.0, timeout - (time.monotonic() - started)))
    except BaseException:  # the parent interrupted (SIGTERM, Ctrl-C) or the work raised: the reader goes with it
        if process.pid is not None:
            process.kill()
            process.join(_REAP_SECONDS)
        raise
    if process.exitcode is None:
        process.kill()
        process.join(_REAP_SECONDS)
        return None
    exitcode = process.exitcode
    process.close()
    return exitcode


def _sweep_stale() -> None:
    """Remove the temporary folders of reads whose process is gone (killed by SIGKILL mid-read).

    A folder is named ``TEMP_PREFIX`` + the reading process's pid: one whose pid no longer runs
    cannot be in use. A pid that runs (the owner, or a process that reused the number) keeps its
    folder; a folder without a pid in its name (an older version's) is left alone.
    """
    root = Path(tempfile.gettempdir())
    try:
        names = [p for p in root.iterdir() if p.name.startswith(TEMP_PREFIX) and p.is_dir()]
    except OSError:
        return
    for folder in names:
        pid = folder.name[len(TEMP_PREFIX):].split("-", 1)[0]
        if not pid.isdigit():
            continue
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            shutil.rmtree(folder, ignore_errors=True)
        except OSError:   # another user's live process: not ours to touch
            continue


def read_step_isolated(path: str, *, timeout: float = READ_TIMEOUT, memory_mb: int = READ_MEMORY_MB) -> list[ReadEntry]:
    """:func:`parasurf.kernel.exchange.read_step`, made safe for untrusted files.

    The text is checked first (:func:`check_step_text`, no child is started for a refused file);
    then the file is read in a forked child process that may take ``timeout`` seconds and add
    ``memory_mb`` MB to the address space it inherits. The entries come back with every field as
    the in-process reader gives it (the shapes through ``BinTools``).

    Parameters
    ----------
    path : str
        The STEP file.
    timeout : float
        Seconds the read may take; the child is killed after them.
    memory_mb : int
        MB of address space the read may add (``RLIMIT_AS`` of the child).

    Returns
    -------
    list of ReadEntry
        One per free shape, in the file's order.

    Raises
    ------
    KernelError
        The text check refused the file (the entity is named), OCCT could not read it (its
        words), or the read timed out, crashed (the signal is named) or ran out of memory (one
        line with the limit).
    """
    path = os.fspath(path)
    if timeout <= 0 or memory_mb <= 0:
        raise ValueError(f"read_step_isolated: timeout and memory_mb must be positive, got {timeout!r}, {memory_mb!r}")
    check_step_text(path)
    try:
        context = multiprocessing.get_context("fork")
    except ValueError:  # no fork on this platform: read in-process, after the text check
        from . import exchange
        return exchange.read_step(path)
    _sweep_stale()
    folder = Path(tempfile.mkdtemp(prefix=f"{TEMP_PREFIX}{os.getpid()}-"))
    try:
        exitcode = _run_child(context, path, folder, timeout, memory_mb)
        return _rebuilt(path, folder, exitcode, timeout, memory_mb)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
