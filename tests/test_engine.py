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
    run_sweep(spec, procs, jobs=2)
    pytest.importorskip("distributed")
    summary = run_sweep(spec, dask, workers=2)
    assert summary == {"cases": 4, "skipped": 0, "ran": 4, "bad_lines": []}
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
        run_sweep(spec, procs, jobs=2)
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
    summary = run_sweep(spec, killed, workers=2)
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
