"""Sweeps on Dask (wholebody.sweep): records for failures, a worker killed mid-task, an
interrupted sweep resumed, the same plans as a serial run, and the bad inputs.

The plans are LittleDog's walking trot (about 10 s each on 2 cores); the infeasible one asks
for a 1.5 m stride, six times the gait's, which the legs cannot reach."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from wholebody import sweep
from wholebody.sweep.record import EVENT_TOPIC
from wholebody.trajectory import Trajectory

distributed = pytest.importorskip("distributed")

WALK = {"gait": "walking_trot"}
INFEASIBLE = {"stride": 1.5}


def four_tasks() -> sweep.Sweep:
    return sweep.Sweep("littledog", grid={"speed": [0.35, 0.4, 0.45]}, fixed=WALK,
                       points=(WALK | INFEASIBLE,))


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as c, distributed.Client(c) as client:
        yield client


@pytest.fixture(scope="module")
def swept(cluster, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    return sweep.run(four_tasks(), out, client=cluster, progress=False)


def test_four_tasks_one_infeasible(swept):
    frame = swept.table
    assert len(frame) == 4 and len(swept.ran) == 4 and not swept.skipped
    infeasible = frame[frame["stride"] == 1.5].iloc[0]
    assert not infeasible["converged"] and infeasible["status"] != "converged (feasible and optimal)"
    assert "infeasible" in infeasible["message"] and infeasible["max_violation"] > 1e-3
    others = frame[frame["stride"] != 1.5]
    assert others["converged"].all() and (others["max_violation"] <= 1e-6).all()
    assert sorted(others["speed"]) == [0.35, 0.4, 0.45]
    assert (frame["attempts"] == 1).all()
    # the physics of each record: certificate, a finite positive cost of transport
    assert others["certificate_passed"].all() and (others["cost_of_transport"] > 0).all()
    for path in frame["plan_path"]:
        assert (swept.folder / path).is_file()
    on_disk = sweep.read_table(swept.folder)
    assert list(on_disk["task_id"]) == list(frame["task_id"])
    assert set(sweep.RECORD_FIELDS) - {"params", "cost_terms"} <= set(on_disk.columns)
    assert all(e == "" for e in on_disk["error"])       # no errors: empty text, not NaN
    import pandas as pd

    parquet = pd.read_parquet(swept.folder / "table.parquet")
    assert list(parquet["task_id"]) == list(frame["task_id"]) and (parquet["stride"] > 0).all()
    provenance = json.loads(frame["provenance"].iloc[0])
    assert provenance["method"] == "scp" and provenance["kernels"].startswith("pinned")
    assert provenance["wholebody"] and provenance["cpu"]


SERIAL = """
import sys
from pathlib import Path
from wholebody import sweep
task = next(t for t in sweep.Sweep.load(sys.argv[1]).tasks() if t.id == sys.argv[2])
record, data = sweep.run_task(task.index, task.id, task.scene, task.params)
Path(sys.argv[3]).write_bytes(data)
"""


def test_records_equal_a_serial_run(swept, tmp_path):
    """A task planned serially, in a process of its own with the Dask workers' environment
    (one BLAS thread: distributed.nanny.pre-spawn-environ), gives the worker's plan bit for bit.
    In a process with multithreaded BLAS the same plan differs by about 1e-10 (docs/sweeps.md)."""
    import dask

    task = next(t for t in four_tasks().tasks() if t.params["speed"] == 0.4)
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(four_tasks().as_dict()))
    env = os.environ | {k: str(v) for k, v in dask.config.get("distributed.nanny.pre-spawn-environ").items()}
    mine = tmp_path / "serial.npz"
    subprocess.run([sys.executable, "-c", SERIAL, str(spec), task.id, str(mine)], env=env, check=True)
    mine, theirs = Trajectory.load(mine), Trajectory.load(swept.folder / f"plans/{task.id}.npz")
    for name in ("t", "q", "v", "r", "rdot", "H"):
        assert np.array_equal(getattr(mine, name), getattr(theirs, name)), name
    for name in mine.forces:
        assert np.array_equal(mine.forces[name], theirs.forces[name]), name


def _worker_pids(client) -> dict:
    return client.run(os.getpid)


def test_worker_killed_mid_task_is_retried(tmp_path):
    spec = sweep.Sweep("littledog", grid={"speed": [0.35, 0.4, 0.45]}, fixed=WALK)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as c, distributed.Client(c) as client:
        outcome = {}
        def sweeping():
            outcome["result"] = sweep.run(spec, tmp_path, client=client, progress=False)

        thread = threading.Thread(target=sweeping)
        thread.start()
        # A task is on a worker before it starts (the worker may still be importing the
        # package): wait until every busy worker's task has logged its start, so that the worker
        # killed is inside a solve (which takes ~10 s) and its task's attempt was counted.
        deadline = time.time() + 120
        busy, started = {}, 0
        while time.time() < deadline and not (busy and started >= len(busy)):
            time.sleep(0.2)
            busy = {w: keys for w, keys in client.processing().items() if keys}
            started = len(client.get_events(EVENT_TOPIC))
        assert busy and started >= len(busy), f"{started} tasks started on {len(busy)} busy workers in 120 s"
        time.sleep(1.0)
        worker = next(iter(busy))
        os.kill(_worker_pids(client)[worker], signal.SIGKILL)
        thread.join(timeout=300)
        assert not thread.is_alive()
    frame = outcome["result"].table
    assert len(frame) == 3 and frame["converged"].all()
    assert frame["attempts"].max() == 2 and (frame["attempts"] >= 1).all()
    assert len(list((tmp_path / "records").glob("*.json"))) == 3


def test_interrupted_sweep_resumes_without_rerunning(tmp_path):
    spec_file = tmp_path / "walk.json"
    spec_file.write_text(json.dumps({"scene": "littledog", "fixed": WALK,
                                     "grid": {"speed": [0.35, 0.4, 0.45]}}))
    out = tmp_path / "out"
    cli = [sys.executable, "-m", "wholebody.cli", "sweep", str(spec_file), "--out", str(out),
           "--workers", "1"]
    proc = subprocess.Popen(cli, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 120
        while time.time() < deadline and not list((out / "records").glob("*.json")):
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)             # the CLI, its cluster and its worker
        proc.wait()
    first = {p.name: p.read_bytes() for p in (out / "records").glob("*.json")}
    assert 1 <= len(first) < 3, "the sweep was not interrupted part way"
    for data in first.values():                         # no record half-written (a killed write
        assert json.loads(data)["task_id"]              # leaves at most a .tmp file)
    result = sweep.run(sweep.Sweep.load(spec_file), out, workers=2, progress=False)
    assert sorted(f"{i}.json" for i in result.skipped) == sorted(first)
    assert not set(result.ran) & set(result.skipped) and len(result.ran) + len(result.skipped) == 3
    for name, data in first.items():
        assert (out / "records" / name).read_bytes() == data     # not planned again, not rewritten
    assert len(result.table) == 3 and result.table["converged"].all()
    assert all(sweep.SweepFolder(out).done(t.id) for t in sweep.Sweep.load(spec_file).tasks())


def test_a_task_that_raises_still_yields_its_record():
    """A plan that raises (here: knots that do not refine the gait's table) is a record with
    status "failed" and the error, and no plan."""
    task = sweep.Sweep("littledog", points=(WALK | {"knots": 30},)).tasks()[0]
    record, plan = sweep.run_task(task.index, task.id, task.scene, task.params)
    assert plan is None and record["status"] == "failed" and not record["converged"]
    assert "ParameterError: knots = 30" in record["error"] and "[21, 41, 61, 81]" in record["error"]
    assert record["task_id"] == task.id and record["params"]["knots"] == 30
    # a speed of 0 is planned as asked, and refused: not replaced by the gait's own
    task = sweep.Sweep("littledog", points=(WALK | {"speed": 0.0},)).tasks()[0]
    record, plan = sweep.run_task(task.index, task.id, task.scene, task.params)
    assert plan is None and record["status"] == "failed" and "speed must be a number > 0" in record["error"]
    assert "got 0.0" in record["error"]


# ---- what happens after the unusual failures, with real processes


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def _scheduler(port: int) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                             "--port", str(port), "--no-dashboard"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 60
    import socket

    while time.time() < deadline:
        with socket.socket() as sock:
            if sock.connect_ex(("127.0.0.1", port)) == 0:
                return proc
        time.sleep(0.2)
    proc.kill()
    raise AssertionError("the scheduler did not start")


def _worker(port: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}",
                             "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def _stop(*procs) -> None:
    for proc in procs:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def test_a_lost_scheduler_ends_the_sweep_in_one_line_and_the_rerun_resumes(tmp_path):
    """A scheduler killed mid-sweep: the command exits 3 with one line (no traceback), every
    record written before is kept, and the same command, with a new scheduler at the same
    address, plans only what is left."""
    spec_file = tmp_path / "walk.json"
    spec_file.write_text(json.dumps({"scene": "littledog", "fixed": WALK,
                                     "grid": {"speed": [0.35, 0.4, 0.45]}}))
    out, port = tmp_path / "out", _free_port()
    cli = [sys.executable, "-m", "wholebody.cli", "sweep", str(spec_file), "--out", str(out), "--scheduler",
           f"tcp://127.0.0.1:{port}"]
    scheduler, worker = _scheduler(port), _worker(port)
    try:
        proc = subprocess.Popen(cli, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 180
        while time.time() < deadline and not list((out / "records").glob("*.json")):
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.2)
        _stop(scheduler)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        _stop(scheduler, worker)
    assert proc.returncode == 3, (stdout, stderr)
    assert "Traceback" not in stderr and stderr.strip().splitlines()[-1].startswith(
        "error: lost the Dask scheduler at tcp://127.0.0.1:"), stderr
    assert "sweep [" in stderr, "the progress logs a line per finished plan"
    first = {p.name: p.read_bytes() for p in (out / "records").glob("*.json")}
    assert 1 <= len(first) < 3
    scheduler, worker = _scheduler(port), _worker(port)
    try:
        again = subprocess.run(cli, capture_output=True, text=True, timeout=600)
    finally:
        _stop(scheduler, worker)
    assert again.returncode == 0, again.stderr
    assert f"{3 - len(first)} planned now, {len(first)} already in" in again.stdout
    assert {p.name: p.read_bytes() for p in (out / "records").glob("*.json") if p.name in first} == first
    assert len(list((out / "records").glob("*.json"))) == 3


def test_a_scheduler_without_workers_is_an_error_that_says_so(tmp_path):
    port = _free_port()
    scheduler = _scheduler(port)
    try:
        started = time.perf_counter()
        with pytest.raises(sweep.NoWorkers,
                           match=r"no Dask worker joined the scheduler at tcp://127.0.0.1:\d+ within 3 s"):
            sweep.run(four_tasks(), tmp_path, scheduler=f"tcp://127.0.0.1:{port}", progress=False,
                      worker_wait=3)
        assert time.perf_counter() - started < 30
    finally:
        _stop(scheduler)
    assert not list((tmp_path / "records").glob("*.json"))


def test_a_worker_killed_past_the_allowed_failures_then_retry_failed(tmp_path):
    """With no failure allowed, a task whose worker dies gets a KilledWorker record (its
    parameters' defaults resolved); --retry-failed plans it again, and the new record keeps the
    failed one in its history."""
    import dask

    spec = sweep.Sweep("littledog", grid={"speed": [0.35, 0.4]}, fixed=WALK)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                     dashboard_address=":0") as c, distributed.Client(c) as client:
        outcome = {}
        thread = threading.Thread(target=lambda: outcome.update(
            result=sweep.run(spec, tmp_path, client=client, progress=False)))
        thread.start()
        deadline = time.time() + 60
        while time.time() < deadline and not any(client.processing().values()):
            time.sleep(0.2)
        time.sleep(2.0)
        os.kill(next(iter(_worker_pids(client).values())), signal.SIGKILL)
        thread.join(timeout=300)
        assert not thread.is_alive()
        first = outcome["result"].table
        failed = first[first["status"] == "failed"]
        assert len(failed) >= 1 and failed["error"].str.startswith("KilledWorker").all()
        assert (failed["stride"] == 0.25).all() and (failed["knots"] == 21).all(), "defaults resolved"
        status = sweep.status(tmp_path)
        assert len(status["failed"]) == len(failed) and not status["pending"]
        again = sweep.run(spec, tmp_path, client=client, progress=False)
        assert again.ran == [] and len(again.table[again.table["status"] == "failed"]) == len(failed)
        retried = sweep.run(spec, tmp_path, client=client, progress=False, retry_failed=True)
    assert sorted(retried.ran) == sorted(failed["task_id"]) and retried.table["converged"].all()
    for task_id in failed["task_id"]:
        record = json.loads((tmp_path / "records" / f"{task_id}.json").read_text())
        assert [h["status"] for h in record["history"]] == ["failed"]
        assert record["history"][0]["error"].startswith("KilledWorker")
    assert "retried" in retried.summary()


def test_a_task_over_its_time_limit_is_recorded_as_timed_out(cluster, tmp_path):
    spec = sweep.Sweep("littledog", points=(WALK,))
    timed = sweep.run(spec, tmp_path, client=cluster, progress=False, task_timeout=0.3)
    row = timed.table.iloc[0]
    assert row["status"] == "timed out" and "time limit reached (0.3 s)" in row["message"]
    assert timed.counts()["failed"] == 1
    done = sweep.run(spec, tmp_path, client=cluster, progress=False, retry_failed=True)
    assert done.table.iloc[0]["converged"]
    with pytest.raises(Exception, match="time_limit must be a number of seconds > 0"):
        sweep.run(spec, tmp_path, client=cluster, progress=False, task_timeout=-1)


def test_a_truncated_plan_is_planned_again_and_stray_files_removed(swept, cluster, tmp_path):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(swept.folder, out)
    victim = next(iter(swept.table["task_id"]))
    plan = out / "plans" / f"{victim}.npz"
    plan.write_bytes(plan.read_bytes()[:200])
    stray = out / "records" / ".abc.json.0123.tmp"
    stray.write_text("{")
    assert sweep.status(out)["pending"] == [victim]
    partial = sweep.read_table(out)
    assert len(partial) == 3 and victim not in set(partial["task_id"])
    again = sweep.run(four_tasks(), out, client=cluster, progress=False)
    assert again.ran == [victim] and not stray.exists()
    assert Trajectory.load(plan).num_knots == 21


def test_a_local_cluster_listens_on_loopback():
    with sweep.connect(workers=1) as client:
        assert client.scheduler.address.startswith("tcp://127.0.0.1:")
        link = client.dashboard_link
        assert "127.0.0.1" in link
        import psutil

        port = int(link.split(":")[2].split("/")[0])
        listening = [c.laddr for c in psutil.Process().net_connections(kind="tcp")
                     if c.status == psutil.CONN_LISTEN and c.laddr.port == port]
        assert listening and all(addr.ip == "127.0.0.1" for addr in listening), listening


# ---- bad input


def test_unknown_parameter_lists_the_valid_ones():
    with pytest.raises(sweep.SweepError, match=r"unknown parameter 'sped'.*\['gait', 'speed', 'stride'"):
        sweep.Sweep("littledog", grid={"sped": [0.5]})
    with pytest.raises(sweep.SweepError, match="unknown parameter 'froude'"):
        sweep.Sweep("littledog", points=({"froude": 1.0},))
    with pytest.raises(sweep.SweepError, match=r"unknown sweep scene 'cheetah'; scenes: \['atlas_running'"):
        sweep.Sweep("cheetah", grid={"speed": [1.0]})


def test_empty_grid():
    with pytest.raises(sweep.SweepError, match="'speed' has no values"):
        sweep.Sweep("littledog", grid={"speed": []})
    with pytest.raises(sweep.SweepError, match="has no plan"):
        sweep.Sweep("littledog")


def test_bad_values_and_spec_files(tmp_path):
    with pytest.raises(sweep.SweepError, match="'speed' must be a number, got 'fast'"):
        sweep.Sweep("littledog", grid={"speed": ["fast"]})
    with pytest.raises(sweep.SweepError, match="'gait'.*'pronk' is not one of"):
        sweep.Sweep("littledog", fixed={"gait": "pronk"}, grid={"speed": [1.0]})
    with pytest.raises(sweep.SweepError, match="both fixed and in the grid"):
        sweep.Sweep("littledog", fixed={"speed": 1.0}, grid={"speed": [1.0]})
    bad = tmp_path / "bad.toml"
    bad.write_text("scene = littledog\n")
    with pytest.raises(sweep.SweepError, match="cannot be read"):
        sweep.Sweep.load(bad)
    (tmp_path / "s.yaml").write_text("")
    with pytest.raises(sweep.SweepError, match=r"\.toml or \.json"):
        sweep.Sweep.load(tmp_path / "s.yaml")
    (tmp_path / "k.json").write_text(json.dumps({"scene": "littledog", "grids": {}}))
    with pytest.raises(sweep.SweepError, match=r"unknown sweep spec keys \['grids'\]"):
        sweep.Sweep.load(tmp_path / "k.json")


def test_unreachable_scheduler_fails_fast(tmp_path):
    started = time.perf_counter()
    with pytest.raises(sweep.SweepError, match="cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'"):
        sweep.run(four_tasks(), tmp_path, scheduler="tcp://127.0.0.1:9", progress=False)
    assert time.perf_counter() - started < 10.0


def test_output_folder_not_writable(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    with pytest.raises(sweep.SweepError, match=r"output folder '.*a_file/out' is not writable"):
        sweep.run(four_tasks(), blocker / "out", workers=1, progress=False)


def test_bad_workers(tmp_path):
    with pytest.raises(sweep.SweepError, match="workers must be an integer >= 1, got 0"):
        sweep.run(four_tasks(), tmp_path, workers=0, progress=False)
    with pytest.raises(sweep.SweepError, match="workers sets the size of a local cluster"):
        sweep.run(four_tasks(), tmp_path, scheduler="tcp://127.0.0.1:9", workers=2, progress=False)


def test_scene_parameters_do_not_shadow_record_fields():
    for scene in sweep.SCENES.values():
        assert not set(scene.names()) & set(sweep.RECORD_FIELDS), scene.name


def test_the_sweep_scenes_are_the_registry_scenes_with_their_parameters():
    """A sweep scene plans the registry's scene: its parameters are the registry scene's (the
    gait picked by `gait`), then the solver's; a None resolves to the scene's own value."""
    from wholebody import scenes
    from wholebody.scenarios import littledog_gaits as gaits

    bound = scenes.scene("littledog", "bound")
    assert sweep.SCENES["littledog"].parameters[1:-2] == bound.parameters
    assert sweep.SCENES["littledog"].parameter("gait").choices == tuple(scenes.names("littledog"))
    assert sweep.SCENES["atlas_running"].parameters[:-2] == scenes.scene("atlas", "running").parameters
    assert bound.resolved({"knots": 81}) == {"speed": 1.2, "stride": 0.55, "knots": 81, "mu": 1.0,
                                             "contact_forces": "interval", "sphere_contact": "rolling",
                                             "residual_bound": 0.0}
    params = {"gait": "bound", "speed": None, "stride": 0.6, "knots": None, "mu": 1.0,
              "contact_forces": "knot", "sphere_contact": "held", "residual_bound": None, "method": "scp",
              "max_iterations": None}
    resolved = params | {"speed": 1.2, "knots": 41, "residual_bound": 0.0}
    assert sweep.SCENES["littledog"].resolve(params) == resolved
    trot = dict(params, gait="running_trot", residual_bound=None)
    assert sweep.SCENES["littledog"].resolve(trot)["residual_bound"] == gaits.RESIDUAL_BOUND


def test_an_outcome_counts_every_solve_of_its_plan(monkeypatch):
    """A gait is planned in more than one solve (its problem, then its residual held): the
    outcome, whose ``result`` is the last solve's, carries every solve's iterations and time."""
    from types import SimpleNamespace

    from wholebody import scenes

    last = SimpleNamespace(iterations=5, time_s=1.0)
    planned = SimpleNamespace(problem=SimpleNamespace(robot="dog"), result=last, trajectory="traj",
                              certificate="report", iterations=12, time_s=3.5)
    monkeypatch.setattr(scenes.Scene, "plan", lambda self, *args, **kwargs: planned)
    scene = sweep.SCENES["littledog"]
    outcome = scene.plan(scene.complete({"gait": "walking_trot"}))
    assert outcome.result is last and (outcome.iterations, outcome.solve_s) == (12, 3.5)
