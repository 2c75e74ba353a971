"""The engine seam: the same sweep serially, in local processes and on a Dask LocalCluster gives
the same records; restart after a killed client; the options; ``import cdpr`` without Dask."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cdpr.engine import Engine, EngineError, Progress, map_tasks
from cdpr.sweep import merge_results, read_results, run_sweep, sweep_from_mapping

SPEC = {  # 4 cases, few points: cheap
    "format": "cdpr-sweep/1",
    "vary": {"platform.mass": [0.05, 0.08], "defaults.torque_max": [0.1, 0.3]},
    "path": {"start": [1.5, 4], "end": [4, 1]},
    "compute": ["index", "check"],
    "points": 9,
}


def _square(x):
    return x * x


def test_map_tasks_serial_and_processes_give_every_result_once():
    items = list(range(7))
    for jobs in (1, 2):
        got = dict(map_tasks(_square, items, jobs=jobs))
        assert got == {i: i * i for i in items}
    with Engine(jobs=2) as e:
        assert e.map(_square, items) == [i * i for i in items] and e(_square, []) == []


def test_engine_options_are_checked():
    with pytest.raises(EngineError, match="jobs"):
        Engine(jobs=0)
    with pytest.raises(EngineError, match="workers"):
        Engine(workers=0)
    with pytest.raises(EngineError, match="not both"):
        Engine(scheduler="tcp://127.0.0.1:1", workers=2)


def test_unreachable_scheduler_is_one_line_exit_2(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(json.dumps(SPEC))
    # the command line in its own interpreter, as `cdpr` runs it, with the client's connect timeout
    # cut from 10 s to 1 s (port 9 refuses at once; the client retries until the timeout)
    argv = ["sweep", "run", str(sweep), "--out", str(tmp_path / "r.jsonl"), "--scheduler", "tcp://127.0.0.1:9"]
    code = ("import sys, cdpr.engine; cdpr.engine.CONNECT_TIMEOUT = '1s'; from cdpr.cli import main; "
            f"sys.exit(main({argv!r}))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "scheduler" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "r.jsonl").exists()  # it was left with its header only


@pytest.mark.parametrize("address, message", [
    ("tls://127.0.0.1:8786", "needs Dask's TLS settings"),  # distributed raised TypeError (no ssl_context)
    ("ucx://127.0.0.1:8786", "needs UCX"),  # TypeError: Can't instantiate abstract class UCXConnector
    ("foo://127.0.0.1:8786", "unknown transport 'foo'"),
])
def test_a_scheduler_address_that_cannot_work_is_refused_before_anything_runs(tmp_path, capsys, address, message):
    pytest.importorskip("distributed")
    if address.startswith("ucx"):
        import importlib.util

        if importlib.util.find_spec("distributed_ucxx") is not None:
            pytest.skip("UCX is installed here")
    from cdpr.cli import main

    sweep = tmp_path / "s.yaml"
    sweep.write_text(json.dumps(SPEC))
    rc = main(["sweep", "run", str(sweep), "--out", str(tmp_path / "r.jsonl"), "--scheduler", address])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == [sweep]


def _records(path):
    return [{k: v for k, v in rec.items()} for rec in merge_results([path])]


def test_same_results_serial_processes_and_dask_local_cluster(tmp_path):
    spec = sweep_from_mapping(SPEC)
    serial, procs, dask = tmp_path / "serial.jsonl", tmp_path / "procs.jsonl", tmp_path / "dask.jsonl"
    run_sweep(spec, serial)
    run_sweep(spec, procs, jobs=2, batch=1)  # batch: on the workers, whatever the job's size
    pytest.importorskip("distributed")
    summary = run_sweep(spec, dask, workers=2, batch=3)
    assert summary == {"cases": 4, "skipped": 0, "ran": 4, "bad_lines": [],
                       "engine": "4 cases in 2 tasks of 3 on 2 workers"}
    ref = _records(serial)
    assert len(ref) == 4 and [r["case"] for r in ref] == [0, 1, 2, 3]
    assert _records(procs) == ref  # exactly: the same floats in the JSON
    assert _records(dask) == ref
    # the files are results files with one line per case after the header, in completion order
    for f in (serial, procs, dask):
        lines = f.read_bytes().splitlines()
        assert lines[0] == b'{"format":"cdpr-sweep-results/1"}' and len(lines) == 5


def _kernel_mode(_):
    from cdpr import _numba

    return _numba.current_mode()


def test_the_command_lines_auto_mode_gives_the_same_bits_in_workers(tmp_path):
    """The command line runs in the kernels' 'auto' mode, a spawned worker's default is 'on': a
    worker must run its task in the caller's mode, or the time-optimal duration and the exact
    check come from the compiled walk in workers and from numpy serially (12 of the 20 cases of
    the shipped sweep differed in the last bit, and `sweep merge` refused the two files)."""
    from cdpr import _numba

    spec = sweep_from_mapping({**SPEC, "compute": ["index", "check", "optimal"]})
    serial, procs = tmp_path / "serial.jsonl", tmp_path / "procs.jsonl"
    with _numba.mode("auto"):
        with Engine(jobs=2) as e:
            assert e.map(_kernel_mode, range(2)) == ["auto", "auto"]
        run_sweep(spec, serial)
        run_sweep(spec, procs, jobs=2, batch=1)
    ref = _records(serial)
    assert len(ref) == 4 and _records(procs) == ref  # to the bit
    assert merge_results([serial, procs]) == ref


def test_a_killed_client_restarts_where_it_stopped(tmp_path):
    """Cases already in the file (a client killed after two results, the second cut short) are
    kept; the restart on Dask runs only the others, and the merge equals the serial run."""
    pytest.importorskip("distributed")
    spec = sweep_from_mapping(SPEC)
    serial = tmp_path / "serial.jsonl"
    run_sweep(spec, serial)
    lines = serial.read_bytes().splitlines(keepends=True)
    killed = tmp_path / "killed.jsonl"
    killed.write_bytes(lines[0] + lines[3] + lines[1][: len(lines[1]) // 2])  # case 2 whole, case 0 cut
    summary = run_sweep(spec, killed, workers=2, batch=1)
    assert summary["skipped"] == 1 and summary["ran"] == 3
    assert read_results(killed).cases == {0, 1, 2, 3}
    assert _records(killed) == _records(serial)


def test_progress_line_has_count_rate_and_time_left():
    import io

    buf = io.StringIO()
    p = Progress("cdpr sweep", stream=buf, every=0.0)
    p(1, 4)
    p(4, 4)
    text = buf.getvalue()
    assert "1/4 cases" in text and "4/4 cases" in text and "/s" in text and "left" in text and text.endswith("\n")


def test_import_cdpr_does_not_import_dask():
    code = ("import sys, cdpr, cdpr.sweep, cdpr.engine; import cdpr.cli.sweep; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# ---------------------------------------------------------------------------------- scale-out
def _jittered(x):
    """``x * x`` after a pause that differs from item to item, so the tasks complete out of order."""
    import time

    time.sleep(0.002 * ((x * 7919) % 5))
    return x * x


def _scaled(shared, x):
    return shared["k"] * x + len(shared["pad"])


@pytest.mark.parametrize("batch", [1, 3, 4, 11, 50])
def test_batches_cover_every_item_exactly_once_in_any_completion_order(batch):
    """11 items in tasks of ``batch``: each index comes back once, with its own result, whatever
    order the tasks complete in (two processes, pauses that shuffle them)."""
    items = list(range(11))
    with Engine(jobs=2, batch=batch) as e:
        got = list(e.as_completed(_jittered, items))
        assert e.note == f"11 items in {-(-11 // batch)} task{'s' * (batch < 11)} of {batch} on 2 workers"
    assert sorted(i for i, _ in got) == items  # every index once
    assert dict(got) == {i: i * i for i in items}


def test_the_plan_sizes_tasks_by_measured_cost_and_keeps_small_jobs_serial(monkeypatch):
    """The plan against its formula: tasks of ceil(TASK_SECONDS / cost) items (at most half a
    worker's share), and parallel only where start + work / cores + a task's tail beats the
    serial time by MIN_SPEEDUP (no compiled kernels in use: their load is not in the start)."""
    import math

    from cdpr import _numba
    from cdpr import engine as eng

    monkeypatch.setattr(_numba, "_LOADED", {})
    e = Engine(jobs=2, batch="auto")
    start = eng.START_SECONDS["processes"]
    for items, cost in [(1000, 0.01), (2000, 0.01), (200, 1.0), (40, 0.5), (10, 0.05), (3, 2.0), (8, 0.4)]:
        p = e.plan(items, cost)
        batch = max(1, min(math.ceil(eng.TASK_SECONDS / cost), math.ceil(items / 4)))
        tasks = math.ceil(items / batch)
        par = start + (items * cost + tasks * eng.TASK_OVERHEAD["processes"]) / 2 + 0.5 * batch * cost
        assert p.batch == batch and p.parallel_seconds == pytest.approx(par)
        assert p.parallel == (items * cost >= eng.MIN_SPEEDUP * par), (items, cost)
    assert e.plan(2000, 0.01).parallel and e.plan(2000, 0.01).batch == 100  # 1 s tasks
    assert not e.plan(10, 0.05).parallel  # 0.5 s of work against 2.5 s of start
    assert not Engine(jobs=1, batch="auto").plan(1000, 1.0).parallel  # one process


def test_a_tiny_job_runs_serially_and_says_so(tmp_path, capsys, monkeypatch):
    """`--jobs 2` on a sweep of 4 cheap cases: no worker is started, the cases run here, and the
    command prints why (the measured cost beside the workers' start; no compiled kernels loaded
    by earlier tests in this process, whose load would be in the start)."""
    from cdpr import _numba
    from cdpr.cli import main

    monkeypatch.setattr(_numba, "_LOADED", {})

    with Engine(jobs=2, batch="auto") as e:
        assert e.map(_square, range(6)) == [i * i for i in range(6)]
        assert e._pool is None and e.used == "serial" and e.cores == 1
        assert e.note.startswith("ran serially: 4 items of ~") and "would not repay the ~2.5 s start of 2 workers" in e.note
    sweep = tmp_path / "s.yaml"
    sweep.write_text(json.dumps(SPEC))
    assert main(["sweep", "run", str(sweep), "--out", str(tmp_path / "r.jsonl"), "--jobs", "2"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[-1].startswith("engine: ran serially: ") and "start of 2 workers" in out[-1]
    assert _records(tmp_path / "r.jsonl") == [run_case_ref(c) for c in range(4)]


def run_case_ref(k):
    """Case ``k`` of SPEC computed directly, in the command line's mode of the compiled kernels
    (the independent reference of a sweep's records)."""
    from cdpr import _numba
    from cdpr.sweep import _jsonable, run_case, sweep_cases

    spec = sweep_from_mapping(SPEC)
    with _numba.mode("auto"):
        return json.loads(json.dumps(_jsonable(run_case(spec, sweep_cases(spec)[k]))))


def test_shared_data_shipped_once_gives_the_same_results():
    """``shared=``: the pool's initializer (or Dask's scatter) hands it to the workers once; a
    second object on the same pool is shipped with its tasks; the results are those of the
    serial map."""
    data = {"k": 3, "pad": "x" * 1000}
    other = {"k": -2, "pad": ""}
    items = list(range(9))
    with Engine(jobs=2, batch=2) as e:
        assert e.map(_scaled, items, shared=data) == [_scaled(data, x) for x in items]
        assert e.map(_scaled, items, shared=other) == [_scaled(other, x) for x in items]  # the pool began with data
        assert e.map(_scaled, items, shared=other) == [_scaled(other, x) for x in items]  # still with its tasks
        assert e.map(_scaled, items, shared=data) == [_scaled(data, x) for x in items]
    pytest.importorskip("distributed")
    with Engine(workers=2, batch=4) as e:
        assert e.map(_scaled, items, shared=data) == [_scaled(data, x) for x in items]
        assert e.map(_scaled, items, shared=other) == [_scaled(other, x) for x in items]


def _imported(name):
    return name in sys.modules


def test_workers_import_what_the_caller_needed_before_their_first_task():
    """A spawned worker imports, in its initializer, the cdpr and scipy modules the caller has
    (the first items ran there): scipy.optimize, which neither cdpr nor this test module imports
    at import time, is there before the first task."""
    import scipy.optimize  # noqa: F401 - what a task would need

    from cdpr.engine import _modules_in_use

    assert "scipy.optimize" in _modules_in_use()
    with Engine(jobs=2, batch=1) as e:
        assert e.map(_imported, ["scipy.optimize", "scipy.optimize"]) == [True, True]


@pytest.mark.slow
def test_sweep_and_orientation_on_a_local_cluster_of_4_workers_give_the_serial_bits(tmp_path):
    """Four workers of a Dask LocalCluster: the sweep's records and the
    orientation workspace's arrays equal the serial ones to the bit (tasks of 1 and 2 items)."""
    pytest.importorskip("distributed")
    import numpy as np

    from cdpr.robot_file import load_robot
    from cdpr.studies.orientation import orientation_set, orientation_workspace
    from pathlib import Path

    spec = sweep_from_mapping(SPEC)
    serial, dask = tmp_path / "serial.jsonl", tmp_path / "dask.jsonl"
    run_sweep(spec, serial)
    summary = run_sweep(spec, dask, workers=4, batch=1)
    assert summary["engine"] == "4 cases in 4 tasks of 1 on 4 workers"
    assert _records(dask) == _records(serial)
    robot = load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")
    O = orientation_set(np.radians(3), np.radians(20), tilt_steps=2, azimuth_steps=2, yaw_steps=2)
    box = ([-1.2, -0.8, 0.6], [1.2, 0.8, 1.4])
    ref = orientation_workspace(robot, (2, 2, 2), O, box=box, chunk=3)
    ws = orientation_workspace(robot, (2, 2, 2), O, box=box, chunk=2, workers=4)
    assert ws.engine == "dask" and ws.cores == 4 and ws.tasks == 4
    for name, a in ref.arrays().items():
        np.testing.assert_array_equal(ws.arrays()[name], a, err_msg=name)


def _doc_blocks(lang):
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "scaling.md").read_text()
    return re.findall(rf"```{lang}\n(.*?)```", text, flags=re.S)


def test_the_cluster_recipes_of_the_docs_use_calls_and_options_that_exist():
    """docs/scaling.md's SLURM and `dask ssh` recipes cannot run here (no cluster): their cdpr
    calls take the keywords they are given, their `cdpr` lines parse with today's options, and the
    `dask ssh` options are those of the installed Dask."""
    import ast
    import inspect
    import shlex

    import cdpr.sweep as sweep_module
    from cdpr.cli import build_parser

    [slurm] = [b for b in _doc_blocks("python") if "SLURMCluster" in b]
    calls = [n for n in ast.walk(ast.parse(slurm)) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)]
    used = {n.func.id: [k.arg for k in n.keywords] for n in calls if n.func.id in ("run_sweep", "load_sweep")}
    assert set(used) == {"run_sweep", "load_sweep"} and "scheduler" in used["run_sweep"]
    for name, keywords in used.items():
        assert set(keywords) <= set(inspect.signature(getattr(sweep_module, name)).parameters), name
    lines = [ln[2:] for b in _doc_blocks("console") for ln in b.splitlines() if ln.startswith("$ ")]
    commands = [shlex.split(ln)[1:] for ln in lines if ln.startswith("cdpr ")]
    assert len(commands) == 3  # two sweeps and a workspace on a cluster
    parser = build_parser()
    for argv in commands:
        args = parser.parse_args(argv)  # SystemExit (a test error) on an option that does not exist
        if "--scheduler" in argv:
            assert args.scheduler.startswith("tcp://")
    pytest.importorskip("distributed")
    from distributed.cli.dask_ssh import main as dask_ssh

    known = {opt for p in dask_ssh.params for opt in p.opts}
    [ssh] = [shlex.split(ln) for ln in lines if ln.startswith("dask ssh ")]
    assert {a for a in ssh if a.startswith("--")} <= known


def test_the_slurm_recipe_matches_dask_jobqueue_where_it_is_installed():
    """Not run where dask-jobqueue is not installed (the project's environment): the arguments
    the recipe gives SLURMCluster and its scale()."""
    pytest.importorskip("dask_jobqueue")
    import ast
    import inspect

    from dask_jobqueue import SLURMCluster

    [slurm] = [b for b in _doc_blocks("python") if "SLURMCluster" in b]
    calls = [n for n in ast.walk(ast.parse(slurm)) if isinstance(n, ast.Call)]
    kw = [k.arg for n in calls if isinstance(n.func, ast.Name) and n.func.id == "SLURMCluster" for k in n.keywords]
    assert {"cores", "memory", "walltime"} <= set(kw)
    accepted = set(inspect.signature(SLURMCluster.__init__).parameters)
    import dask_jobqueue.core as core

    accepted |= set(inspect.signature(core.JobQueueCluster.__init__).parameters)
    accepted |= set(inspect.signature(core.Job.__init__).parameters)
    assert set(kw) <= accepted
    assert "jobs" in inspect.signature(SLURMCluster.scale).parameters


def _spatial_robot():
    from pathlib import Path

    from cdpr.robot_file import load_robot

    return load_robot(Path(__file__).resolve().parents[1] / "examples" / "robots" / "spatial_8_cables.yaml")


def test_a_tiny_job_on_a_local_cluster_starts_no_cluster(tmp_path, monkeypatch):
    """`--workers 2` on a job the plan keeps serial: the sweep and the orientation workspace run
    without ever starting the LocalCluster (made to fail here), and say so."""
    pytest.importorskip("distributed")
    import distributed
    import numpy as np

    from cdpr.studies.orientation import orientation_workspace

    def refuse(*args, **kwargs):
        raise AssertionError("a LocalCluster was started")

    monkeypatch.setattr(distributed, "LocalCluster", refuse)
    summary = run_sweep(sweep_from_mapping(SPEC), tmp_path / "r.jsonl", workers=2)
    assert summary["ran"] == 4 and summary["engine"].startswith("ran serially: ")
    ws = orientation_workspace(_spatial_robot(), (2, 2, 1), np.zeros((1, 3)), workers=2)
    assert ws.engine == "serial" and ws.engine_note.startswith("ran serially: 4 positions in one call")


def test_orientation_chunks_sized_by_the_plan_give_the_serial_bits(monkeypatch):
    """The automatic chunking's whole path on a small grid (probe blocks of 2 and 3 positions,
    serial calls of 4, every job sent to the workers): the arrays are the serial ones to the bit,
    every position computed once."""
    import numpy as np

    from cdpr import engine as eng
    from cdpr.studies import orientation as om

    robot = _spatial_robot()
    O = om.orientation_set(np.radians(3), np.radians(20), tilt_steps=2, azimuth_steps=2, yaw_steps=2)
    box = ([-1.2, -0.8, 0.6], [1.2, 0.8, 1.4])
    ref = om.orientation_workspace(robot, (3, 2, 2), O, box=box)
    monkeypatch.setattr(om, "SERIAL_CHUNK", 4)
    monkeypatch.setattr(om, "PROBE_POSITIONS", (2, 3))
    monkeypatch.setattr(eng, "MIN_SPEEDUP", 0.0)
    ws = om.orientation_workspace(robot, (3, 2, 2), O, box=box, jobs=2)
    assert ws.engine == "processes" and ws.engine_note.startswith("7 positions of ~")
    assert ws.tasks == 2 + -(-7 // int(ws.engine_note.split(" tasks of ")[1].split()[0]))
    for name, a in ref.arrays().items():
        np.testing.assert_array_equal(ws.arrays()[name], a, err_msg=name)


@pytest.mark.parametrize("argv, message", [
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--batch", "0"], "--batch: expected auto or a whole number >= 1"),
    (["sweep", "run", "s.yaml", "--out", "r.jsonl", "--batch", "Auto"], "got 'Auto'"),
    (["workspace", "orientation", "examples/robots/spatial_8_cables.yaml", "--chunk", "1.5"],
     "--chunk: expected auto or a whole number >= 1 of positions per task, got '1.5'"),
])
def test_a_bad_batch_or_chunk_is_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, message):
    from pathlib import Path

    from cdpr.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text(json.dumps(SPEC))
    argv = [str(Path(__file__).resolve().parents[1] / a) if a.startswith("examples/") else a for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]  # nothing written


def test_a_scheduler_whose_workers_are_still_queued_gets_the_job():
    """On a batch system the workers join after the client connects: a tiny job is still planned
    for them (tasks sized for one worker), not run on the client's machine."""
    pytest.importorskip("distributed")
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, dashboard_address=":0") as cluster:
        with Engine(scheduler=cluster.scheduler_address, batch="auto") as e:
            p = e.plan(10, 0.01)
            assert p.parallel and p.batch == 5 and "none had joined" in p.note  # two tasks at least
