"""Parts in worker processes: what ``parasurf build/check/gallery --jobs N`` runs.

A part goes to a worker as a :class:`Task` (its script, its position in the script, its name):
the worker runs the script once, keeps its parts, and processes the parts it is sent with
:func:`parasurf.app.pipeline.process_part`; only the :class:`PartRecord` comes back, never a
shape. Workers are started with the ``spawn`` method: the kernel is not thread-safe, and a
``fork`` of a process that has imported OCP copies its state mid-flight.

:func:`run_in_processes` hands one task at a time to each worker over its own pipe, so the
parent always knows which part a worker is on: a worker that dies (a crash in the kernel) is
replaced, and that part alone is reported failed with the signal or exit code. The same
:func:`process_task` runs on a Dask cluster (:mod:`parasurf.app.dask_runner`).
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from multiprocessing import connection, get_context
from pathlib import Path
from typing import Any

from .._waits import sliced
from .record import PartRecord

__all__ = ["Task", "Options", "Outcome", "default_jobs", "tasks_of", "longest_first", "process_task",
           "run_in_processes", "START_METHOD"]

#: how worker processes are started (see the module docstring; measured in benchmarks/bench_parallel.py)
START_METHOD = "spawn"


@dataclass(frozen=True)
class Task:
    """One part to process: where a worker finds it, and where its record goes in the report.

    ``path`` is the script's absolute path (the worker loads it; its folder may differ);
    ``script`` is the script as the user named it, for the record, as a serial run writes it.
    """

    index: int
    path: str
    script: str
    position: int
    name: str


@dataclass(frozen=True)
class Options:
    """What :func:`parasurf.app.pipeline.process_part` takes besides the part (the same for every part)."""

    outdir: str | None
    formats: tuple
    unit: str
    pictures: bool
    samples: tuple | None
    against: Any = None          # the run's --against files (parasurf.app.against.AgainstFiles)
    operations: bool = False     # check the library operations too


@dataclass(frozen=True)
class Outcome:
    """What became of a task: its record, or why there is none.

    ``crashed`` says why the task gave no record (the worker died, or the task raised outside the
    stages, which record their own failures); ``folder_error`` that the output folder could not be
    written, which stops the run as it stops a serial one.
    """

    index: int
    record: PartRecord | None = None
    crashed: str | None = None
    folder_error: str | None = None


def default_jobs() -> int:
    """One worker per core this process may run on (its CPU affinity where the system has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def tasks_of(pairs: Iterable[tuple[Path, Any]]) -> list[Task]:
    """The tasks of ``collect``'s (script, part) pairs, in their order (the report's)."""
    tasks: list[Task] = []
    seen: dict[str, int] = {}
    for index, (script, part) in enumerate(pairs):
        path = str(Path(script).resolve())
        position = seen[path] = seen.get(path, -1) + 1
        tasks.append(Task(index, path, str(script), position, part.name))
    return tasks


def longest_first(tasks: list[Task], seconds: dict[str, float]) -> list[Task]:
    """The order to hand the tasks out in: the longest first, by an earlier run's ``seconds`` per part name.

    A long part handed out last keeps one worker busy after the others have finished; parts with no
    earlier time come first of all (they may be long), in their own order. The report keeps the
    tasks' order (``Task.index``) whatever the order they ran in.
    """
    return sorted(tasks, key=lambda t: (t.name in seconds, -seconds.get(t.name, 0.0), t.index))


# ---------------------------------------------------------------------------
# the worker's side (a worker process here, or a Dask worker)
# ---------------------------------------------------------------------------
#: parts of the scripts this process has loaded: path -> ((mtime_ns, size), parts)
_SCRIPTS: dict = {}
#: one part at a time per process: the kernel is not thread-safe (a Dask worker may run threads)
_KERNEL_LOCK = threading.Lock()


def _script_parts(path: str) -> list:
    """The parts of a script, loaded once per process (again only when the file changed)."""
    from . import scripts

    stat = os.stat(path)
    stamp = (stat.st_mtime_ns, stat.st_size)
    cached = _SCRIPTS.get(path)
    if cached is None or cached[0] != stamp:
        # Loaded here directly: the run's own collect() has already tried it in a child process.
        cached = _SCRIPTS[path] = (stamp, scripts._load_here(path))
    return cached[1]


def _part_of(task: Task):
    """The task's part as this process loads it, or why it cannot be had."""
    from ..errors import UserError

    try:
        parts = _script_parts(task.path)
    except (OSError, UserError) as exc:
        return None, f"worker: {exc}"
    part = parts[task.position] if task.position < len(parts) else None
    if part is None or part.name != task.name:
        # A script whose parts depend on something else than its text (random, time, files).
        return None, (f"worker: {task.script} gave part {getattr(part, 'name', None)!r} at position "
                      f"{task.position}, not {task.name!r} (its parts differ from run to run)")
    return part, None


def _blas_single_thread():
    """One BLAS thread: N workers on N cores must not each start a pool of N threads."""
    import threadpoolctl

    return threadpoolctl.threadpool_limits(limits=1, user_api="blas")


def process_task(task: Task, options: Options) -> Outcome:
    """Process one part where this function runs; returns its :class:`Outcome`.

    Parameters
    ----------
    task : Task
    options : Options

    Returns
    -------
    Outcome
        The record; or, when the output folder cannot be written, ``folder_error``; or, when the
        script cannot be loaded here or processing raised outside the stages, ``crashed``.
    """
    from . import pipeline
    from .scripts import one_line

    with _KERNEL_LOCK:
        part, why = _part_of(task)
        if part is None:
            return Outcome(task.index, crashed=why)
        outdir = None if options.outdir is None else Path(options.outdir)
        try:
            with _blas_single_thread():
                record = pipeline.process_part(part, outdir, formats=options.formats, unit=options.unit,
                                               pictures=options.pictures, samples=options.samples,
                                               script=task.script, against=options.against,
                                               operations=options.operations)
        except OSError as exc:
            return Outcome(task.index, folder_error=str(pipeline.folder_error(outdir, exc)))
        except Exception as exc:  # noqa: BLE001 - the part fails, the worker goes on
            return Outcome(task.index, crashed=f"worker: {one_line(exc)}")
    return Outcome(task.index, record=record)


def _worker_main(conn) -> None:
    """A worker process: process the tasks sent on ``conn`` until it sends ``None``."""
    # Ctrl-C reaches the whole process group: the parent stops the workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # The parent's stdout carries the summary or the JSON report: kernel chatter goes to stderr.
    os.dup2(2, 1)
    while True:
        try:
            message = conn.recv()
        except EOFError:  # the parent is gone
            break
        if message is None:
            break
        conn.send(process_task(*message))
    # Skip the interpreter's teardown (seconds for OCP's thousands of classes): nothing is left
    # to save but the standard streams.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


# ---------------------------------------------------------------------------
# the parent's side
# ---------------------------------------------------------------------------
def _death(exitcode: int | None) -> str:
    if exitcode is not None and exitcode < 0:
        try:
            return f"signal {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"signal {-exitcode}"
    return f"exit code {exitcode}"


class _Worker:
    """One worker process, its end of the pipe, and the task it is on (``None``: idle)."""

    def __init__(self, context):
        self.conn, child = context.Pipe(duplex=True)
        self.process = context.Process(target=_worker_main, args=(child,), daemon=False,
                                       name="parasurf-worker")
        self.process.start()
        child.close()
        self.task: Task | None = None

    def send(self, task: Task, options: Options) -> None:
        self.task = task
        self.conn.send((task, options))

    def receive(self) -> Outcome:
        """The outcome of its task: the record it sent, or, when it died, why."""
        task, self.task = self.task, None
        assert task is not None, "receive() from an idle worker"
        try:
            return self.conn.recv()
        except (EOFError, OSError):
            self.process.join(5)
            return Outcome(task.index, crashed=f"the worker process died ({_death(self.process.exitcode)}) "
                                               f"while processing the part")

    @property
    def alive(self) -> bool:
        return self.process.is_alive()

    def stop(self) -> None:
        """Ask an idle worker to finish, terminate a busy one (the run is stopping early); ``kill`` is the
        last resort."""
        if self.task is None:
            with contextlib.suppress(OSError):
                self.conn.send(None)
            self.process.join(2)
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.conn.close()


def _wait(busy: list[_Worker]) -> list[_Worker]:
    """The busy workers that have something to say: a result on the pipe, or their death."""
    handles = [w.conn for w in busy] + [w.process.sentinel for w in busy]
    # in slices: a SIGTERM that one of numpy's threads took is handled within one (parasurf/_waits.py)
    ready = set(sliced(lambda t: connection.wait(handles, timeout=t), None))
    return [w for w in busy if w.conn in ready or w.process.sentinel in ready]


def run_in_processes(tasks: list[Task], options: Options, jobs: int, on_done: Callable[[Outcome], None],
                     *, on_start: Callable[[Task], None] | None = None,
                     start_method: str = START_METHOD) -> None:
    """Process ``tasks`` in ``jobs`` worker processes; ``on_done`` is called as each finishes.

    Parameters
    ----------
    tasks : list of Task
    options : Options
    jobs : int
        Worker processes (no more than there are tasks are started).
    on_done : callable
        Called in the parent with every :class:`Outcome`, in the order they finish; what it raises
        stops the run (the workers are stopped).
    on_start : callable, optional
        Called with each task as it is sent to a worker.
    start_method : {"spawn", "forkserver"}
        How worker processes start.
    """
    context = get_context(start_method)
    pending = deque(tasks)
    workers: list[_Worker] = []
    try:
        workers = [_Worker(context) for _ in range(min(jobs, len(pending)))]
        for worker in workers:
            _dispatch(worker, pending, options, on_start)
        while any(w.task is not None for w in workers):
            for worker in _wait([w for w in workers if w.task is not None]):
                on_done(worker.receive())
                if not worker.alive and pending:
                    worker.conn.close()
                    workers[workers.index(worker)] = worker = _Worker(context)
                _dispatch(worker, pending, options, on_start)
    finally:
        for worker in workers:
            worker.stop()


def _dispatch(worker: _Worker, pending: deque, options: Options, on_start) -> None:
    if pending and worker.alive:
        task = pending.popleft()
        if on_start is not None:
            on_start(task)
        worker.send(task, options)
