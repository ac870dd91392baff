"""Parts in worker processes (``--jobs N``) and on a Dask cluster (``--scheduler ADDRESS``).

The report of a parallel run must be the serial run's (same parts in the same order, same
figures, same pictures), and a part that fails or kills its worker must not stop the others.
The serial run is the reference: nothing here is compared with a value computed by the code
under test on the same path. Workers run the real kernel (stand-ins monkeypatched in this
process would not reach them), on small parts with a coarse check grid; no test asserts on time.
"""
from __future__ import annotations

import io
import pickle
import textwrap
import types
from pathlib import Path

import pytest

from parasurf.app import cli, dask_runner, parallel, pipeline
from parasurf.app.pipeline import UserError
from parasurf.app.record import PartRecord, Status

#: keys of a report that differ from run to run whatever runs the parts
_CLOCK = ("generated",)
_SUMMARY_CLOCK = ("elapsed", "slowest")

_FAMILY = '''
import os
import signal

import parasurf as ps


class Killer(ps.Sphere):
    """A sphere whose evaluation kills the process evaluating it (a stand-in for a kernel crash)."""

    def evaluate(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGKILL)


def parts():
    for i in range({count}):
        if i == {killer}:
            yield ps.Part("killer", Killer(1.0), book=(ps.BookValue("Q", (0.1, 0.2), (0, 0, 0), (0, 0, 0)),))
        elif i == {wrong}:
            # the printed value is not the surface's point: a failed part (book values), not a crash
            yield ps.Part("wrong", ps.Cylinder(1.0, 2.0), solid=False, samples=(8, 8),
                          book=(ps.BookValue("Q", (0.0, 0.0), (9, 9, 9), (9, 9, 9)),))
        elif i % 2:
            yield ps.Part(f"cone{{i}}", ps.Cone(1.0 + 0.1 * i, 0.5, 2.0), solid=False, samples=(8, 8))
        else:
            yield ps.Part(f"cyl{{i}}", ps.Cylinder(1.0 + 0.1 * i, 2.0 + 0.2 * i), solid=False, samples=(8, 8))
'''


def family(folder: Path, count: int, *, killer: int = -1, wrong: int = -1, file: str = "family.py") -> Path:
    """A part script whose ``parts()`` yields ``count`` small cylinders and cones."""
    path = folder / file
    path.write_text(textwrap.dedent(_FAMILY.format(count=count, killer=killer, wrong=wrong)))
    return path


def comparable(report: dict) -> dict:
    """The report without what the clock decides (timings, dates)."""
    out = {k: v for k, v in report.items() if k not in _CLOCK}
    out["summary"] = {k: v for k, v in report["summary"].items() if k not in _SUMMARY_CLOCK}
    out["parts"] = [{k: v for k, v in p.items() if k != "timings"} for p in report["parts"]]
    return out


# ---------------------------------------------------------------------------
# tasks, options, the worker's side in this process
# ---------------------------------------------------------------------------
def test_tasks_number_parts_within_their_script(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    parts = [types.SimpleNamespace(name=n) for n in ("p", "q", "r")]
    tasks = parallel.tasks_of([(a, parts[0]), (a, parts[1]), (b, parts[2])])
    assert [(t.index, t.position, t.name) for t in tasks] == [(0, 0, "p"), (1, 1, "q"), (2, 0, "r")]
    assert tasks[0].path == str(a.resolve()) and tasks[0].script == str(a)
    assert pickle.loads(pickle.dumps(tasks)) == tasks


def test_longest_parts_are_handed_out_first(tmp_path):
    tasks = parallel.tasks_of([(tmp_path / "a.py", types.SimpleNamespace(name=n)) for n in "pqrst"])
    seconds = {"p": 1.0, "q": 30.0, "s": 5.0, "t": 5.0}
    # r has no earlier time: first; then by earlier seconds, longest first, ties in their own order
    assert [t.name for t in parallel.longest_first(tasks, seconds)] == ["r", "q", "s", "t", "p"]
    assert parallel.longest_first(tasks, {}) == tasks


def test_earlier_seconds_come_from_the_folders_report(tmp_path):
    assert pipeline._previous_seconds(None) == {} and pipeline._previous_seconds(tmp_path) == {}
    (tmp_path / "report.json").write_text('{"parts": [{"name": "a", "timings": {"total": 2.5}}]}')
    assert pipeline._previous_seconds(tmp_path) == {"a": 2.5}
    (tmp_path / "report.json").write_text('{"parts": [{"name": "a"}]}')   # an older schema: no timings
    assert pipeline._previous_seconds(tmp_path) == {}


def test_default_jobs_is_every_core_of_the_process():
    import os

    expected = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    assert parallel.default_jobs() == expected >= 1


@pytest.mark.parametrize("jobs", [0, -1, 1.5, "2", True])
def test_run_refuses_a_bad_jobs(tmp_path, jobs):
    with pytest.raises(ValueError, match="jobs: expected a positive number"):
        pipeline.run([family(tmp_path, 2)], None, jobs=jobs)


def test_process_task_names_a_script_whose_parts_changed(tmp_path):
    script = family(tmp_path, 3)
    task = parallel.Task(0, str(script.resolve()), str(script), 1, "not-the-name")
    outcome = parallel.process_task(task, parallel.Options(None, (), "mm", False, (8, 8)))
    assert outcome.record is None and outcome.folder_error is None
    assert "gave part 'cone1' at position 1, not 'not-the-name'" in outcome.crashed


def test_process_task_reports_an_unwritable_folder(tmp_path):
    # The folder is the run's, not the part's: it stops the run as in a serial one.
    script = family(tmp_path, 1)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    task = parallel.tasks_of([(script, types.SimpleNamespace(name="cyl0"))])[0]
    outcome = parallel.process_task(task, parallel.Options(str(blocker / "out"), ("stl",), "mm", False, (8, 8)))
    assert outcome.record is None and outcome.crashed is None
    assert outcome.folder_error.startswith(f"{blocker / 'out'}: cannot write")


def test_failed_record_of_a_crashed_part_leaves_no_file(tmp_path):
    import parasurf as ps

    part = ps.Part("gone", ps.Sphere(1.0))
    (tmp_path / "gone.step").write_text("an earlier run's\n")
    record = pipeline.failed_record(part, "s.py", "mm", "the worker process died (signal SIGKILL)", tmp_path)
    assert record.status is Status.FAILED and record.reason == "the worker process died (signal SIGKILL)"
    assert not (tmp_path / "gone.step").exists()
    assert set(record.to_dict()) >= set(pipeline.PartRecord.__dataclass_fields__) - {"picture_sources"}


# ---------------------------------------------------------------------------
# worker processes: the serial run's report, whatever a part does
# ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def serial_and_parallel(tmp_path_factory):
    """The same script (a failing part among passing ones) built serially and with --jobs 2."""
    folder = tmp_path_factory.mktemp("family")
    script = family(folder, 5, wrong=2)
    runs = {}
    for jobs in (1, 2):
        stream = io.StringIO()
        out = folder / f"out{jobs}"
        report = pipeline.run([script], out, formats=("stl",), samples=(8, 8), jobs=jobs, progress=True,
                              stream=stream)
        runs[jobs] = report, out, stream.getvalue()
    return runs


@pytest.mark.slow
def test_parallel_report_is_the_serial_one(serial_and_parallel):
    (serial, _, _), (parallel_report, _, _) = serial_and_parallel[1], serial_and_parallel[2]
    assert [p["name"] for p in serial["parts"]] == ["cyl0", "cone1", "wrong", "cone3", "cyl4"]
    assert [p["status"] for p in serial["parts"]] == ["passed", "passed", "failed", "passed", "passed"]
    assert comparable(parallel_report) == comparable(serial)


@pytest.mark.slow
def test_parallel_files_and_pictures_are_the_serial_ones(serial_and_parallel):
    (_, one, _), (_, two, _) = serial_and_parallel[1], serial_and_parallel[2]
    files = sorted(p.relative_to(one) for p in one.rglob("*") if p.is_file() and p.suffix in (".stl", ".png"))
    assert files == sorted(p.relative_to(two) for p in two.rglob("*") if p.is_file() and p.suffix in (".stl", ".png"))
    assert not (one / "wrong.stl").exists()        # a failed part leaves no file, in either run
    for rel in files:
        assert (one / rel).read_bytes() == (two / rel).read_bytes(), rel


@pytest.mark.slow
def test_parallel_progress_counts_every_part(serial_and_parallel):
    text = serial_and_parallel[2][2]
    assert "5/5 (1 failed)" in text and text.endswith("\n")
    assert all(name in text for name in ("cyl0", "cone1", "wrong", "cone3", "cyl4"))


@pytest.mark.slow
def test_a_worker_that_dies_fails_its_part_alone(tmp_path):
    script = family(tmp_path, 5, killer=1)
    report = pipeline.run([script], None, samples=(8, 8), jobs=2, progress=False)
    parts = report["parts"]
    assert [p["name"] for p in parts] == ["cyl0", "killer", "cyl2", "cone3", "cyl4"]
    assert [p["status"] for p in parts] == ["passed", "failed", "passed", "passed", "passed"]
    assert parts[1]["reason"] == "the worker process died (signal SIGKILL) while processing the part"
    assert report["summary"]["failed"] == 1 and not report["summary"]["ok"]


@pytest.mark.slow
def test_an_unwritable_folder_stops_the_run_and_its_workers(tmp_path):
    # The pictures folder cannot be made (a file is in the way): the folder's error, as in a serial run.
    import multiprocessing

    out = tmp_path / "out"
    out.mkdir()
    (out / "pictures").write_text("in the way\n")
    with pytest.raises(UserError, match="cannot write"):
        pipeline.run([family(tmp_path, 4)], out, formats=("stl",), samples=(8, 8), jobs=2)
    assert multiprocessing.active_children() == []


# ---------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("value", ["0", "-2", "two"])
def test_cli_refuses_a_bad_jobs(tmp_path, capsys, value):
    code = cli.main(["check", str(family(tmp_path, 2)), "--jobs", value])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert "--jobs: expected a positive number of worker processes" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("argv, jobs, scheduler", [
    ([], "default", None),
    (["--jobs", "3"], 3, None),
    (["--scheduler", "tcp://10.0.0.5:8786"], "default", "tcp://10.0.0.5:8786"),
])
@pytest.mark.parametrize("command", ["build", "check", "gallery"])
def test_cli_passes_jobs_and_scheduler(tmp_path, monkeypatch, command, argv, jobs, scheduler):
    seen = {}

    def run(scripts, outdir, **kwargs):
        seen.update(kwargs)
        return {"parts": [], "summary": {"total": 0, "passed": 0, "flagged": 0, "failed": 0,
                                         "unexpected_passes": 0, "ok": True}}

    monkeypatch.setattr(pipeline, "run", run)
    monkeypatch.setattr(parallel, "default_jobs", lambda: 7)
    script = family(tmp_path, 1)
    head = ["gallery", "--examples", str(tmp_path)] if command == "gallery" else [command, str(script)]
    assert cli.main(head + ["-o", str(tmp_path / "o")] * (command != "check") + argv) == 0
    assert seen["jobs"] == (7 if jobs == "default" else jobs) and seen["scheduler"] == scheduler


# ---------------------------------------------------------------------------
# a Dask cluster
# ---------------------------------------------------------------------------
def _facts_client(facts, threads=2):
    return types.SimpleNamespace(wait_for_workers=lambda n, timeout: None, run=lambda f: facts,
                                 nthreads=lambda: {w: threads for w in facts})


def test_cluster_workers_must_run_this_parasurf_undaemonic():
    mine = dask_runner.worker_facts()[0]
    client = _facts_client({"tcp://a:1": (mine, False), "tcp://b:1": (mine, False)})
    assert dask_runner._check_workers(client, "tcp://s:8786") == 4
    with pytest.raises(UserError, match=r"tcp://b:1 has 0\.0\.0-other"):
        dask_runner._check_workers(_facts_client({"tcp://a:1": (mine, False), "tcp://b:1": ("0.0.0-other", False)}),
                                   "tcp://s:8786")
    with pytest.raises(UserError, match="DASK_DISTRIBUTED__WORKER__DAEMON=False"):
        dask_runner._check_workers(_facts_client({"tcp://a:1": (mine, True)}), "tcp://s:8786")


def test_unreachable_scheduler_is_a_user_error(tmp_path, monkeypatch):
    monkeypatch.setattr(dask_runner, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(UserError, match="tcp://127.0.0.1:9: cannot reach the Dask scheduler"):
        pipeline.run([family(tmp_path, 2)], None, scheduler="tcp://127.0.0.1:9")


def test_missing_distributed_is_a_user_error(tmp_path, monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "distributed", None)
    with pytest.raises(UserError, match=r"pip install 'parasurf\[cluster\]'"):
        pipeline.run([family(tmp_path, 2)], None, scheduler="tcp://127.0.0.1:9")


@pytest.fixture(scope="module")
def cluster():
    """Two single-threaded worker processes; not daemonic (the self-check starts a child), one death
    enough to fail a task (a crash is not retried three times), and no task sent to a worker ahead of
    time (the scheduler counts a death against every task the worker holds)."""
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    config = {"distributed.worker.daemon": False, "distributed.scheduler.allowed-failures": 0,
              "distributed.scheduler.worker-saturation": 1.0, "distributed.logging.distributed": "error"}
    with dask.config.set(config), distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                           dashboard_address=None) as local:
        yield local


@pytest.mark.slow
def test_a_family_streams_through_the_cluster(tmp_path, cluster):
    count, bound = 9, 3
    script = family(tmp_path, count, killer=4, wrong=7)
    pairs = pipeline.collect([script])
    outcomes = []
    run = dask_runner.run_on_cluster(parallel.tasks_of(pairs), parallel.Options(None, (), "mm", False, (8, 8)),
                                     cluster.scheduler_address, outcomes.append, in_flight=bound)
    assert run.done == count and 1 <= run.most_in_flight <= bound
    assert sorted(o.index for o in outcomes) == list(range(count))
    for outcome in outcomes:
        # records back, never shapes: an outcome is a few kilobytes of plain values
        assert outcome.record is None or isinstance(outcome.record, PartRecord)
        assert len(pickle.dumps(outcome)) < 20_000
    killed = next(o for o in outcomes if o.index == 4)
    assert killed.record is None and killed.crashed.startswith("the Dask workers died while processing the part")
    by_index = {o.index: o.record for o in outcomes if o.record is not None}
    assert [by_index[i].status for i in (0, 1, 7, 8)] == [Status.PASSED, Status.PASSED, Status.FAILED,
                                                           Status.PASSED]


@pytest.mark.slow
def test_cluster_report_is_the_serial_one(tmp_path, cluster):
    script = family(tmp_path, 4, wrong=1)
    serial = pipeline.run([script], tmp_path / "serial", formats=("stl",), samples=(8, 8), pictures=False)
    stream = io.StringIO()
    on_cluster = pipeline.run([script], tmp_path / "cluster", formats=("stl",), samples=(8, 8), pictures=False,
                              scheduler=cluster.scheduler_address, progress=True, stream=stream)
    assert comparable(on_cluster) == comparable(serial)
    assert "4/4 (1 failed)" in stream.getvalue()
    for name in ("cyl0", "cyl2", "cone3"):
        assert (tmp_path / "cluster" / f"{name}.stl").read_bytes() == (tmp_path / "serial" / f"{name}.stl").read_bytes()
