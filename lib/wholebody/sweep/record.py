"""One plan of a sweep, run as one task: :func:`run_task` plans a parameter set and returns its
record (the schema: :data:`RECORD_FIELDS`) and its plan file's bytes. It never raises for a
plan that fails: the record then says why."""

from __future__ import annotations

import os
import socket
import tempfile
import time
import traceback
from datetime import UTC, datetime
from pathlib import Path

from ..energetics import cost_of_transport
from ..provenance import of_plan
from ..trajopt.solvers import TIMED_OUT as SOLVE_TIMED_OUT
from ..verify import airborne_knots, longest_run
from .scenes import get_scene

EVENT_TOPIC = "wholebody-sweep-attempt"
FAILED = "failed"           # a record's status when planning raised (or a worker died under it)
TIMED_OUT = "timed out"     # ... when the solve reached the sweep's task timeout

# The record of one task, field by field (the table's columns, besides one column per
# parameter, named as the parameter, and one per cost term, named cost.TERM).
RECORD_FIELDS = {
    "index": "the task's place in the sweep (grid combinations, then points)",
    "task_id": "a hash of the scene and every parameter: the same plan has the same id",
    "scene": "the sweep scene",
    "converged": "the solver converged (feasible within its tolerance, and optimal)",
    "feasible": "every constraint set within the solver's tolerance",
    "status": "converged / feasible, not converged / did not converge / failed (an error) / timed out",
    "message": "the solver's own account of how it stopped (why, when it did not converge)",
    "error": "the exception, when planning raised one (empty otherwise)",
    "iterations": "solver iterations, every solve's",
    "solve_s": "the solver's time [s], every solve's",
    "wall_s": "the whole task's time [s]: building, solving, certifying, saving",
    "cost": "the objective at the solution",
    "max_violation": "the largest constraint-set violation (transcription units)",
    "base_residual_mg": "the certificate's whole-body floating-base residual [m g]",
    "certificate_passed": "wholebody.verify.verify_trajectory passed",
    "flight_knots": "the longest run of knots with every contact point off its surfaces",
    "cost_of_transport": "sum h |tau . qdot| / (m g distance) (wholebody.energetics)",
    "plan_path": "the saved plan (.npz, wholebody.trajectory), relative to the sweep folder",
    "params": "(in the table: one column per parameter) the values planned with, defaults resolved",
    "cost_terms": "(in the table: one column cost.TERM per term) the cost's terms",
    "attempts": "how many times the task was started: more than 1 when a worker died under it",
    "worker": "the host and process that planned it",
    "finished": "when the record was written (UTC, ISO 8601)",
    "history": "the records this one replaced (retry_failed): their status, error, attempts, worker",
    "provenance": "what planned it: package version, solver and its options, numerical kernels, processor",
}


def _worker_event(task_id: str, token: str) -> None:
    """Tell the scheduler that this attempt of the task started (counted into ``attempts``)."""
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):       # not on a Dask worker: a serial run
        return
    worker.log_event(EVENT_TOPIC, {"task": task_id, "token": token})


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _empty(index: int, task_id: str, scene: str, params: dict) -> dict:
    record = dict.fromkeys(RECORD_FIELDS)
    record.update(index=index, task_id=task_id, scene=scene, converged=False, feasible=False,
                  error="", message="", attempts=1, worker=f"{socket.gethostname()}:{os.getpid()}",
                  params=get_scene(scene).resolve(params), cost_terms={}, history=[], finished=_now())
    return record


def failed_record(index: int, task_id: str, scene: str, params: dict, error: str) -> dict:
    """The record of a task that yielded nothing but an error."""
    record = _empty(index, task_id, scene, params)
    record.update(status=FAILED, error=error, worker="")
    return record


def run_task(index: int, task_id: str, scene: str, params: dict, token: str = "",
             time_limit: float | None = None) -> tuple[dict, bytes | None]:
    """Plan one parameter set of ``scene``, its solve stopped at ``time_limit`` [s]: (record,
    the plan's .npz bytes or None)."""

    _worker_event(task_id, token)
    started = time.perf_counter()
    record = _empty(index, task_id, scene, params)
    try:
        outcome = get_scene(scene).plan(params, time_limit=time_limit)
    except Exception as e:      # noqa: BLE001 - a failed plan is a record, not a lost task
        record.update(status=FAILED, error=f"{type(e).__name__}: {e}",
                      message=traceback.format_exc(limit=3).strip().splitlines()[-1])
        record["wall_s"] = time.perf_counter() - started
        return record, None
    result, traj, report, robot = outcome.result, outcome.trajectory, outcome.report, outcome.robot
    timed_out = result.message.startswith(SOLVE_TIMED_OUT)
    record.update(params=dict(outcome.params), converged=bool(result.success and result.converged),
                  feasible=bool(result.success), status=TIMED_OUT if timed_out else result.status(),
                  message=result.message,
                  provenance=of_plan(params.get("method", "scp"))
                  | {"time_limit_s": time_limit, "max_iterations": params.get("max_iterations")},
                  iterations=int(outcome.iterations), solve_s=float(outcome.solve_s), cost=float(result.cost),
                  max_violation=float(result.max_violation),
                  base_residual_mg=float(report.value("inverse dynamics floating-base residual")),
                  certificate_passed=bool(report.passed),
                  flight_knots=int(longest_run(airborne_knots(robot, traj))),
                  cost_terms={k: float(v) for k, v in result.cost_terms.items()})
    try:
        record["cost_of_transport"] = cost_of_transport(robot, traj)
    except Exception as e:      # noqa: BLE001
        record["error"] = f"cost of transport: {type(e).__name__}: {e}"
    traj.status = result.status()
    traj.provenance = record["provenance"]
    with tempfile.TemporaryDirectory() as scratch:
        path = traj.save(Path(scratch) / "plan.npz")
        data = path.read_bytes()
    record["wall_s"] = time.perf_counter() - started
    record["finished"] = _now()
    return record, data

