"""A sweep's output folder, written so that nothing half-written is ever read back as done:

    OUT/sweep.json          the spec
    OUT/records/ID.json     one record per finished task (wholebody.sweep.record)
    OUT/plans/ID.npz        its plan, when it has one
    OUT/table.csv           every record of the sweep, one row each (rewritten at the end)

Every file is written to a temporary name in its folder and renamed into place (an atomic
rename on POSIX filesystems), the plan before its record; a record counts as done only when it
parses and its plan file is there."""

from __future__ import annotations

import json
import os
import uuid
from pathlib import Path

from .scenes import SweepError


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
        """Create the folders, or say why the output folder cannot be written."""
        try:
            for folder in (self.root, self.records, self.plans):
                folder.mkdir(parents=True, exist_ok=True)
            atomic_write(self.root / ".write-test", b"")
            (self.root / ".write-test").unlink()
        except OSError as e:
            raise SweepError(f"the sweep's output folder '{self.root}' is not writable: "
                             f"{e.strerror or e}") from e

    def record_path(self, task_id: str) -> Path:
        return self.records / f"{task_id}.json"

    def done(self, task_id: str) -> dict | None:
        """The task's record if it is complete (it parses, and its plan file exists), else None."""
        path = self.record_path(task_id)
        try:
            record = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            return None
        plan = record.get("plan_path")
        if plan and not (self.root / plan).is_file():
            return None
        return record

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


def table(records: list[dict]):
    """A pandas DataFrame of records, one row each: the record's fields, one column per
    parameter and one per cost term (cost.TERM)."""
    import pandas as pd

    rows = []
    for record in records:
        row = {k: v for k, v in record.items() if k not in ("params", "cost_terms")}
        row |= record.get("params", {})
        row |= {f"cost.{k}": v for k, v in record.get("cost_terms", {}).items()}
        rows.append(row)
    return pd.DataFrame(rows)


def write_table(folder: SweepFolder, frame) -> Path:
    path = folder.root / "table.csv"
    atomic_write(path, frame.to_csv(index=False).encode())
    return path


def read_table(root: str | Path):
    """A sweep folder's table.csv as a DataFrame."""
    import pandas as pd

    path = Path(root) / "table.csv"
    if not path.is_file():
        raise SweepError(f"'{root}' has no table.csv: is it a sweep's output folder (has the sweep "
                         f"finished)?")
    return pd.read_csv(path, keep_default_na=False, na_values=[""])
