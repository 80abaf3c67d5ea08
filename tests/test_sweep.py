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
        deadline = time.time() + 60
        busy = {}
        while time.time() < deadline and not busy:
            busy = {w: keys for w, keys in client.processing().items() if keys}
            time.sleep(0.2)
        assert busy, "no task started within 60 s"
        time.sleep(3.0)                                 # well into the solve (it takes ~10 s)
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
    assert "SweepError: knots = 30" in record["error"] and "[21, 41, 61, 81]" in record["error"]
    assert record["task_id"] == task.id and record["params"]["knots"] == 30
    # a speed of 0 is planned as asked, and refused: not replaced by the gait's own
    task = sweep.Sweep("littledog", points=(WALK | {"speed": 0.0},)).tasks()[0]
    record, plan = sweep.run_task(task.index, task.id, task.scene, task.params)
    assert plan is None and record["status"] == "failed" and "speed must be > 0, got 0.0" in record["error"]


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
