"""Part scripts: run a plain Python file and collect the parts it lists (see :mod:`parasurf.part`).

Every mistake of the script's author is a :class:`~parasurf.errors.UserError` in one line,
``file:line: Type: message``, naming the line of the script where it happened.

The scripts are first loaded in a child Python process with a time limit (:func:`probe`), and
only then in this one: a script that ends the interpreter (``os._exit``), crashes it (a
segfault in user code) or never finishes would otherwise end or hang the run with no word,
or with exit status 0. The child costs one interpreter start and ``import parasurf``
(~0.3 s) per run, whatever the number of scripts.
"""
from __future__ import annotations

import contextlib
import importlib
import json
import os
import queue
import signal
import subprocess
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from pathlib import Path

from ..errors import UserError
from ..part import Part, name_key

__all__ = ["load_parts", "collect", "probe", "one_line", "SCRIPT_TIME_LIMIT"]

#: seconds one part script may take to load (its module body and ``parts()``)
SCRIPT_TIME_LIMIT = 60.0
#: seconds the child may take to start Python and import parasurf before the first script
_START_LIMIT = 60.0


def one_line(exc: BaseException) -> str:
    """``Type: message`` of an exception, on one line."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _script_location(exc: BaseException, script: Path) -> str:
    """``file:line`` of the deepest traceback frame inside ``script`` (where its author can look)."""
    if isinstance(exc, SyntaxError) and exc.filename and Path(exc.filename).resolve() == script:
        return f"{script}:{exc.lineno}"
    line = None
    for frame in traceback.extract_tb(exc.__traceback__):
        with contextlib.suppress(OSError):
            if Path(frame.filename).resolve() == script:
                line = frame.lineno
    return f"{script}:{line}" if line is not None else str(script)


def _syntax_message(exc: SyntaxError, script: Path) -> str:
    where = ""
    if exc.filename and Path(exc.filename).resolve() != script:
        where = f" (in {exc.filename}:{exc.lineno})"  # a module the script imports
    return f"{type(exc).__name__}: {exc.msg}{where}"


@contextlib.contextmanager
def _script_dir_on_path(folder: Path):
    # Running ``python PART.py`` puts the script's folder first on sys.path; do the same,
    # so a part script can import a helper module next to it.
    sys.path.insert(0, str(folder))
    try:
        yield
    finally:
        with contextlib.suppress(ValueError):
            sys.path.remove(str(folder))


def _existing(path) -> Path:
    script = Path(path)
    if not script.exists():
        raise UserError(f"{script}: no such file")
    if not script.is_file():
        raise UserError(f"{script}: not a file")
    return script.resolve()


def _run_script(script: Path) -> dict:
    """The script's module namespace; what it raises as a one-line UserError."""
    try:
        with _script_dir_on_path(script.parent):
            return _run_path(script)
    except KeyboardInterrupt:  # and Terminated (SIGTERM), one of them
        raise
    except SyntaxError as exc:
        raise UserError(f"{_script_location(exc, script)}: {_syntax_message(exc, script)}") from None
    except SystemExit as exc:
        raise UserError(f"{script}: the script called sys.exit({exc.code!r})") from None
    except BaseException as exc:  # noqa: BLE001 - any error of the script is the user's to see
        raise UserError(f"{_script_location(exc, script)}: {one_line(exc)}") from None


def _run_path(script: Path) -> dict:
    import runpy

    return runpy.run_path(str(script), run_name="__parasurf_part__")


def _listed(namespace: dict, script: Path) -> tuple[object, str]:
    """What the script lists (``PARTS``, or what ``parts()`` returns) and where it came from."""
    if "PARTS" in namespace:
        return namespace["PARTS"], "PARTS"
    if not callable(namespace.get("parts")):
        raise UserError(f"{script}: defines neither a PARTS list nor a parts() function")
    try:
        found = namespace["parts"]()
        # A family may yield its variants: list them here, where what the generator raises is the script's.
        return (list(found) if isinstance(found, Iterator) else found), "parts()"
    except KeyboardInterrupt:  # and Terminated (SIGTERM), one of them
        raise
    except SystemExit as exc:
        raise UserError(f"{script}: parts() called sys.exit({exc.code!r})") from None
    except BaseException as exc:  # noqa: BLE001
        raise UserError(f"{_script_location(exc, script)}: parts() raised {one_line(exc)}") from None


def _checked_parts(found: object, script: Path, where: str) -> list[Part]:
    """``found`` as a list of Part with names distinct ignoring case, or a UserError saying what is wrong."""
    if isinstance(found, Part):
        found = [found]
    if not isinstance(found, list | tuple):
        raise UserError(f"{script}: {where}: expected a list of parasurf.Part, got {type(found).__name__}")
    names: dict[str, str] = {}
    for i, p in enumerate(found):
        if not isinstance(p, Part):
            raise UserError(f"{script}: {where}[{i}]: expected a parasurf.Part, got {type(p).__name__}")
        other = names.get(name_key(p.name))
        if other == p.name:
            raise UserError(f"{script}: {where}[{i}]: part name {p.name!r} is used twice")
        if other is not None:
            raise UserError(f"{script}: {where}[{i}]: part names {other!r} and {p.name!r} differ only in case "
                            "(their files would be one on macOS and Windows)")
        names[name_key(p.name)] = p.name
    if not found:
        raise UserError(f"{script}: {where} is empty")
    return list(found)


def _load_here(path) -> list[Part]:
    """Run the script in this process (see :func:`load_parts`)."""
    script = _existing(path)
    found, where = _listed(_run_script(script), script)
    return _checked_parts(found, script, where)


def _collect_here(paths, on_script=None) -> list[tuple[Path, Part]]:
    """Load the scripts in this process; ``on_script(i)`` is called before script ``i`` runs."""
    pairs: list[tuple[Path, Part]] = []
    seen: dict[str, tuple[str, object]] = {}
    for i, path in enumerate(paths):
        if on_script is not None:
            on_script(i)
        for part in _load_here(path):
            key = name_key(part.name)
            if key in seen:
                other, where = seen[key]
                if other == part.name:
                    raise UserError(f"{path}: part name {part.name!r} is also used in {where}")
                raise UserError(f"{path}: part name {part.name!r} differs only in case from {other!r} in {where} "
                                "(their files would be one on macOS and Windows)")
            seen[key] = (part.name, path)
            pairs.append((Path(path), part))
    return pairs


# ---------------------------------------------------------------------------
# the child process: load the scripts there first
# ---------------------------------------------------------------------------
#: the child: mirror this process's import path, then load the scripts and report on its stdout
_CHILD = ("import json, sys; sys.path[:] = json.loads(sys.argv[1]); "
          "from parasurf.app import scripts; scripts._child_main(sys.argv[2:])")


def _child_main(paths: list[str]) -> None:
    """In the child: one JSON line per event on the original stdout, the scripts' own output discarded.

    Events: ``{"ready": true}`` once parasurf is imported, ``{"begin": i}`` before script ``i``,
    then ``{"ok": true}`` or ``{"error": message}`` (the one-line UserError of loading here).
    """
    with contextlib.suppress(ImportError, ValueError, OSError):
        import resource  # POSIX: a script that crashes here leaves no core file behind

        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    report = os.fdopen(os.dup(1), "w", encoding="utf-8")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # a script's prints (Python or C level) must not mix with the events

    def send(**event) -> None:
        report.write(json.dumps(event) + "\n")
        report.flush()

    send(ready=True)
    try:
        _collect_here(paths, on_script=lambda i: send(begin=i))
    except UserError as exc:
        send(error=str(exc))
    else:
        send(ok=True)
    report.close()
    os._exit(0)  # done: skip the scripts' atexit hooks and finalisers, whatever they would do


def _spawn(paths: list[str]) -> subprocess.Popen:
    args = [sys.executable, "-c", _CHILD, json.dumps(sys.path), *[os.fspath(p) for p in paths]]
    # A session of its own: a timeout kills the script's own children too; Ctrl-C reaches this
    # process, which stops the child in turn.
    return subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            start_new_session=os.name == "posix")


def _stop(child: subprocess.Popen) -> None:
    with contextlib.suppress(OSError):
        if os.name == "posix":
            os.killpg(child.pid, signal.SIGKILL)
        else:
            child.kill()
    with contextlib.suppress(subprocess.TimeoutExpired):
        child.wait(timeout=10)


def _events(stream, into: queue.Queue) -> None:
    for line in stream:
        with contextlib.suppress(ValueError):
            into.put(json.loads(line))
    into.put(None)


def _ended(child: subprocess.Popen, script) -> str:
    """What a child that stopped without a verdict did, in words."""
    code = child.wait()
    if code < 0:
        with contextlib.suppress(ValueError):
            name = signal.Signals(-code).name
            what = {"SIGSEGV": "a segmentation fault", "SIGABRT": "an abort", "SIGBUS": "a bus error",
                    "SIGFPE": "a floating-point exception"}.get(name, "a signal")
            return f"{script}: the script crashed the Python process ({name}, {what})"
        return f"{script}: the script crashed the Python process (signal {-code})"
    return (f"{script}: the script ended the Python process itself (exit status {code}, as os._exit does) "
            "before its parts were listed")


def _verdict(child: subprocess.Popen, events: queue.Queue, paths: list[Path], time_limit: float) -> bool:
    """Follow the child's events: True when the scripts loaded there, False when the child never
    started (loading here is then all there is); a UserError for a script that failed there."""
    current, ready = None, False
    deadline = time.monotonic() + _START_LIMIT
    while True:
        try:
            event = events.get(timeout=max(deadline - time.monotonic(), 0.0))
        except queue.Empty:
            if current is None:
                return False
            raise UserError(f"{paths[current]}: the script did not finish loading within {time_limit:g} s "
                            "(stopped; an endless loop?)") from None
        if event is None:
            if not ready:
                return False
            raise UserError(_ended(child, paths[0 if current is None else current]))
        if "begin" in event:
            current, deadline = int(event["begin"]), time.monotonic() + time_limit
        elif "error" in event:
            raise UserError(str(event["error"]))
        elif "ok" in event:
            return True
        ready = True


def probe(paths, time_limit: float = SCRIPT_TIME_LIMIT, *, meanwhile: str | None = None) -> bool:
    """Load the part scripts in a child process first, with ``time_limit`` seconds per script.

    Parameters
    ----------
    paths : sequence of path
        The part scripts, in order (as for :func:`collect`).
    time_limit : float
        Seconds each script may take to load (module body and ``parts()``).
    meanwhile : str, optional
        A module to import in a thread of this process while the child works, started once the
        child is (an import holds the interpreter lock while it loads a library: started first, it
        would hold up the child's start) and joined before this returns, so that no import runs
        beside the scripts loaded here afterwards.

    Returns
    -------
    bool
        True when they loaded there; False when no child process could be started or import
        parasurf (this process then loads them with no such protection).

    Raises
    ------
    UserError
        What loading them here would raise, or, in one line naming the script, that it crashed
        the Python process (a signal such as SIGSEGV), ended it itself (``os._exit``) or did not
        finish within the time limit.
    """
    paths = [Path(p) for p in paths]
    if not sys.executable:
        return False  # embedded without an interpreter to start
    try:
        child = _spawn(paths)
    except OSError:
        return False
    events: queue.Queue = queue.Queue()
    threading.Thread(target=_events, args=(child.stdout, events), daemon=True).start()
    helper = None
    if meanwhile is not None:
        helper = threading.Thread(target=_quiet_import, args=(meanwhile,), name="parasurf-prefetch", daemon=True)
        helper.start()
    try:
        loaded = _verdict(child, events, paths, time_limit)
        with contextlib.suppress(subprocess.TimeoutExpired):
            child.wait(timeout=10)  # it ends right after its verdict
    finally:
        if child.poll() is None:
            _stop(child)
        if child.stdout is not None:
            child.stdout.close()
        if helper is not None:
            helper.join()
    return loaded


def load_parts(path, *, time_limit: float = SCRIPT_TIME_LIMIT) -> list[Part]:
    """Run a part script and return the parts it lists.

    Parameters
    ----------
    path : str or os.PathLike
        A Python file with a module-level ``PARTS`` list of :class:`~parasurf.part.Part`,
        or a function ``parts()`` returning such a list.
    time_limit : float
        Seconds the script may take to load in the child process (see :func:`probe`).

    Returns
    -------
    list of Part

    Raises
    ------
    UserError
        The file is missing or not a file, the script raises (reported in one line as
        ``file:line: Type: message``), calls ``sys.exit``, ends or crashes the Python process,
        does not finish in time, defines neither ``PARTS`` nor ``parts()``, or what it lists is
        not a list of ``Part`` with names distinct ignoring case.
    """
    probe([path], time_limit)
    return _load_here(path)


def collect(paths, *, time_limit: float = SCRIPT_TIME_LIMIT, meanwhile: str | None = None) -> list[tuple[Path, Part]]:
    """Load every part script in ``paths``; (script, part) pairs with names unique ignoring case over all.

    The scripts are loaded in one child process first (:func:`probe`), then here, so that a
    part is collected only from a script that loads safely, before any kernel call.

    ``meanwhile`` names a module this process imports while the child loads the scripts (the
    kernel: most of a one-part build's start); see :func:`probe`.
    """
    probe(paths, time_limit, meanwhile=meanwhile)
    return _collect_here(paths)


def _quiet_import(name: str) -> None:
    """Import ``name``; a failure is left for the real import to report."""
    with contextlib.suppress(Exception):
        importlib.import_module(name)
