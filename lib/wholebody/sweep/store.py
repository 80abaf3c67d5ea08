"""A sweep's output folder, written so that nothing half-written is ever read back as done:

    OUT/sweep.json          the spec
    OUT/records/ID.json     one record per finished task (wholebody.sweep.record)
    OUT/plans/ID.npz        its plan, when it has one
    OUT/running.json        the tasks running now, while a sweep runs (wholebody sweep status)
    OUT/table.csv, .parquet every record of the sweep, one row each (rewritten at the end)

Every file is written to a temporary name in its folder and renamed into place (an atomic
rename on POSIX filesystems), the plan before its record; a record counts as done only when it
parses and its plan file loads. Temporary files a killed writer left are removed when the
folder is prepared again."""

from __future__ import annotations

import io
import json
import os
import uuid
from pathlib import Path

from ..errors import WholeBodyError
from ..trajectory import Trajectory
from .record import FAILED, TIMED_OUT
from .scenes import SweepError, get_scene
from .spec import Sweep


def atomic_write(path: Path, data: bytes) -> None:
    """``data`` to ``path`` through a temporary file in the same folder and a rename."""
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex}.tmp"
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


class SweepFolder:
    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.records = self.root / "records"
        self.plans = self.root / "plans"

    def prepare(self) -> None:
        """Create the folders and remove the temporary files a killed writer left, or say why
        the output folder cannot be written."""
        try:
            for folder in (self.root, self.records, self.plans):
                folder.mkdir(parents=True, exist_ok=True)
                for stale in folder.glob(".*.tmp"):
                    stale.unlink()
            atomic_write(self.root / ".write-test", b"")
            (self.root / ".write-test").unlink()
        except OSError as e:
            raise SweepError(f"the sweep's output folder '{self.root}' is not writable: "
                             f"{e.strerror or e}") from e

    def record_path(self, task_id: str) -> Path:
        return self.records / f"{task_id}.json"

    def done(self, task_id: str) -> dict | None:
        """The task's record if it is complete (it parses, and its plan file loads), else None."""

        path = self.record_path(task_id)
        try:
            record = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return None
        plan = record.get("plan_path")
        if plan:
            try:
                Trajectory.load(self.root / plan)
            except WholeBodyError:
                return None
        return record

    def records_on_disk(self) -> list[dict]:
        """Every complete record in the folder, in task order."""
        found = [self.done(path.stem) for path in self.records.glob("*.json")]
        return sorted((r for r in found if r is not None), key=lambda r: r.get("index", 0))

    def write_running(self, task_ids: list[str], pid: int | None) -> None:
        """Which tasks run now, and the process that runs the sweep (none: nothing runs)."""
        atomic_write(self.root / "running.json", json.dumps({"tasks": task_ids, "pid": pid}).encode())

    def running(self) -> list[str]:
        """The tasks ``running.json`` says run now, if the process that wrote it still runs."""
        try:
            data = json.loads((self.root / "running.json").read_text())
        except (OSError, json.JSONDecodeError):
            return []
        pid = data.get("pid")
        if pid is None:
            return []
        try:
            os.kill(pid, 0)
        except OSError:
            return []
        return list(data.get("tasks", []))

    def write(self, record: dict, plan: bytes | None) -> dict:
        """Store a task's plan (if any), then its record."""
        if plan is not None:
            path = self.plans / f"{record['task_id']}.npz"
            atomic_write(path, plan)
            record["plan_path"] = str(path.relative_to(self.root))
        atomic_write(self.record_path(record["task_id"]), json.dumps(record, indent=1, default=str).encode())
        return record

    def write_spec(self, spec: dict) -> None:
        atomic_write(self.root / "sweep.json", json.dumps(spec, indent=1).encode())


TEXT_COLUMNS = ("status", "message", "error", "worker", "plan_path", "finished", "scene", "task_id")
NESTED = ("params", "cost_terms", "history", "provenance")


def table(records: list[dict], sweep=None):
    """A pandas DataFrame of records (None skipped), one row each: the record's fields, one column
    per parameter (every default resolved, with ``sweep`` for records that lack them) and one
    per cost term (cost.TERM); the history and the provenance as JSON text."""
    import pandas as pd

    scene = None if sweep is None else sweep_scene(sweep)
    rows = []
    for record in records:
        if record is None:
            continue
        row = {k: v for k, v in record.items() if k not in NESTED}
        params = record.get("params", {})
        row |= scene.resolve(params) if scene is not None else params
        row |= {f"cost.{k}": v for k, v in record.get("cost_terms", {}).items()}
        row |= {k: json.dumps(record.get(k), default=str) for k in ("history", "provenance")}
        rows.append(row)
    frame = pd.DataFrame(rows)
    for column in TEXT_COLUMNS:
        if column in frame:
            frame[column] = frame[column].fillna("").astype(str)
    return frame


def sweep_scene(sweep):
    return get_scene(sweep.scene)


def write_table(folder: SweepFolder, frame) -> Path:
    """The table as CSV and as Parquet; returns the CSV's path."""
    path = folder.root / "table.csv"
    atomic_write(path, frame.to_csv(index=False).encode())
    try:
        buffer = io.BytesIO()
        frame.to_parquet(buffer, index=False)
        atomic_write(folder.root / "table.parquet", buffer.getvalue())
    except ImportError:         # pyarrow comes with the sweeps extra
        pass
    return path


def read_table(root: str | Path):
    """A sweep folder's records as a DataFrame, at any time: a finished sweep's, or the records
    written so far by one that runs or was interrupted."""

    folder = SweepFolder(root)
    if not (folder.root / "sweep.json").is_file():
        raise SweepError(f"'{root}' is not a sweep's output folder (it has no sweep.json)")
    spec = Sweep.from_dict(json.loads((folder.root / "sweep.json").read_text()))
    return table(folder.records_on_disk(), spec)


def status(root: str | Path) -> dict[str, list[str]]:
    """The tasks of a sweep folder by state: converged, not converged, failed (errors, dead
    workers, time limits), running (as the sweep's process says, while it runs), pending."""

    folder = SweepFolder(root)
    if not (folder.root / "sweep.json").is_file():
        raise SweepError(f"'{root}' is not a sweep's output folder (it has no sweep.json)")
    tasks = Sweep.from_dict(json.loads((folder.root / "sweep.json").read_text())).tasks()
    running = set(folder.running())
    out: dict[str, list[str]] = {state: [] for state in ("converged", "not converged", "failed", "running",
                                                         "pending")}
    for t in tasks:
        record = folder.done(t.id)
        if record is None:
            out["running" if t.id in running else "pending"].append(t.id)
        elif record["status"] in (FAILED, TIMED_OUT):
            out["failed"].append(t.id)
        else:
            out["converged" if record["converged"] else "not converged"].append(t.id)
    return out
