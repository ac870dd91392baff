"""Parts on a Dask distributed cluster: what ``parasurf build/check/gallery --scheduler ADDRESS`` runs.

The tasks are those of the worker processes (:mod:`parasurf.app.parallel`): a worker loads the part
script from its path and runs :func:`~parasurf.app.parallel.process_task`, so the scripts and the
output folder must be at the same paths on every worker (a shared file system), with the same
parasurf version installed. Tasks are submitted as they go, never more than ``in_flight`` at a
time, and each result is released as soon as it is read: a family of thousands of variants streams
through with only records (never shapes) coming back to this process.

A part whose worker dies is retried on another up to the scheduler's ``allowed-failures`` (3), then
failed with the reason; the scheduler counts a death against every task the worker held, so a
scheduler with ``worker-saturation`` 1.0 sends none ahead and a crash costs no other part a retry.
"""
from __future__ import annotations

import uuid
from collections.abc import Callable
from dataclasses import dataclass

from ..errors import UserError
from .parallel import Options, Outcome, Task, process_task

__all__ = ["run_on_cluster", "ClusterRun", "worker_facts"]

#: how long to wait for the scheduler to answer before it is a user error
CONNECT_TIMEOUT = "10s"
#: tasks in flight per worker thread of the cluster (enough to keep every thread fed)
IN_FLIGHT_PER_THREAD = 2


@dataclass
class ClusterRun:
    """What a run on the cluster did: the bound on tasks in flight, the most there were, the parts done."""

    in_flight: int
    most_in_flight: int = 0
    done: int = 0


def worker_facts() -> tuple[str, bool]:
    """(parasurf's version, whether this process is daemonic) where this runs: on a worker, checked.

    A daemonic process cannot start children, and the B-rep self-check runs in one
    (:mod:`parasurf.kernel.validity`).
    """
    import multiprocessing

    import parasurf

    return str(parasurf.__version__), bool(multiprocessing.current_process().daemon)


def _client(address: str):
    try:
        from distributed import Client
    except ImportError:
        raise UserError("--scheduler needs the distributed package: pip install 'parasurf[cluster]'") from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise UserError(f"{address}: cannot reach the Dask scheduler ({type(exc).__name__}: {exc})") from None


def _check_workers(client, address: str) -> int:
    """The cluster's worker threads; no worker, another parasurf or daemonic workers are user errors."""
    try:
        client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        facts = client.run(worker_facts)
    except TimeoutError:
        raise UserError(f"{address}: the Dask scheduler has no workers (start some: dask worker {address})") from None
    except Exception as exc:  # noqa: BLE001 - a worker without parasurf cannot unpickle the call
        raise UserError(f"{address}: the Dask workers cannot run parasurf ({type(exc).__name__}: {exc})") from None
    mine = worker_facts()[0]
    other = sorted(f"{w} has {version}" for w, (version, _) in facts.items() if version != mine)
    if other:
        raise UserError(f"{address}: workers with another parasurf than {mine}: {', '.join(other)}")
    if any(daemon for _, daemon in facts.values()):
        raise UserError(f"{address}: the Dask workers are daemonic processes, which cannot start the B-rep "
                        "self-check's child process: start them with DASK_DISTRIBUTED__WORKER__DAEMON=False")
    return sum(client.nthreads().values())


def _outcome(future, task: Task) -> Outcome:
    """The task's outcome; a task that raised or whose workers died is the part's failure, with why."""
    from distributed import KilledWorker

    if future.status == "finished":
        return future.result()
    try:
        exc = future.exception()
    except Exception as cancelled:  # noqa: BLE001 - a cancelled future has no exception to give
        exc = cancelled
    if isinstance(exc, KilledWorker):
        return Outcome(task.index, crashed=f"the Dask workers died while processing the part ({exc})")
    return Outcome(task.index, crashed=f"Dask task: {type(exc).__name__}: {' '.join(str(exc).split())}")


def run_on_cluster(tasks: list[Task], options: Options, address: str, on_done: Callable[[Outcome], None], *,
                   on_start: Callable[[Task], None] | None = None, in_flight: int | None = None) -> ClusterRun:
    """Process ``tasks`` on the Dask cluster of the scheduler at ``address``.

    Parameters
    ----------
    tasks : list of Task
        Their scripts (``Task.path``) and ``options.outdir`` must be reachable at those paths on the workers.
    options : Options
    address : str
        The scheduler, e.g. ``tcp://10.0.0.5:8786``.
    on_done : callable
        Called here with every :class:`Outcome` as it arrives; what it raises stops the run.
    on_start : callable, optional
        Called with each task as it is submitted.
    in_flight : int, optional
        Most tasks submitted and not yet read back (default: two per worker thread of the cluster).

    Returns
    -------
    ClusterRun

    Raises
    ------
    UserError
        The scheduler cannot be reached, has no workers, or its workers run another parasurf.
    """
    client = _client(address)   # first: it says so when distributed is not installed
    try:
        from distributed import as_completed

        threads = _check_workers(client, address)
        run = ClusterRun(in_flight or IN_FLIGHT_PER_THREAD * threads)
        _stream(client, as_completed(loop=client.loop), iter(tasks), options, on_done, on_start, run)
    finally:
        client.close()
    return run


def _stream(client, completed, tasks, options: Options, on_done, on_start, run: ClusterRun) -> None:
    """Keep ``run.in_flight`` tasks submitted; read each result back as it completes, then drop it."""
    prefix, waiting = f"parasurf-{uuid.uuid4().hex[:8]}", {}

    def submit() -> None:
        task = next(tasks, None)
        if task is None:
            return
        if on_start is not None:
            on_start(task)
        # pure=False and a key of our own: two equal tasks are still two parts; retries are the scheduler's.
        future = client.submit(process_task, task, options, key=f"{prefix}-{task.index}", pure=False)
        waiting[future.key] = task, future
        completed.add(future)
        run.most_in_flight = max(run.most_in_flight, len(waiting))

    for _ in range(run.in_flight):
        submit()
    try:
        for future in completed:
            task, _ = waiting.pop(future.key)
            outcome = _outcome(future, task)
            future.release()   # the worker may forget the result: only the record is kept, here
            run.done += 1
            on_done(outcome)
            submit()
    finally:
        if waiting:  # stopped early (a user error, Ctrl-C): nothing left running for us
            client.cancel([future for _, future in waiting.values()])
