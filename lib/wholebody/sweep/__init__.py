"""Parameter sweeps on Dask: many plans at once, on one machine or a cluster, with nothing lost.

A :class:`Sweep` is a scene (:data:`SCENES`: its parameters, their types, defaults and
meanings) and a grid or list of parameter sets. :func:`run` plans each set as one task on a
``distributed`` cluster (a LocalCluster sized to the machine, or a scheduler by address), and
stores each task's record (:data:`RECORD_FIELDS`) and plan as it finishes, atomically, in the
output folder (:mod:`.store`); running again with the same folder skips what is stored, so an
interrupted sweep resumes. A plan that raises or does not converge still yields its record,
with the reason; a task whose worker died is retried by the scheduler, and its record counts
the attempts; ``run(..., retry_failed=True)`` plans the failed ones again. A lost scheduler or
a cluster without workers stops the sweep (:class:`SweepStopped`) with every finished record
kept. :func:`read_table` and :func:`status` read a folder at any time. The schema and the
commands: ``docs/sweeps.md``."""

from .record import FAILED, RECORD_FIELDS, TIMED_OUT, run_task
from .runner import (
    CONNECT_TIMEOUT,
    WORKER_WAIT_S,
    NoWorkers,
    SchedulerLost,
    SweepResult,
    SweepStopped,
    connect,
    machine_workers,
    run,
)
from .scenes import SCENES, Outcome, Parameter, SweepError, SweepScene, get_scene
from .spec import Sweep, Task, task_id
from .store import SweepFolder, read_table, status

__all__ = ["CONNECT_TIMEOUT", "FAILED", "RECORD_FIELDS", "SCENES", "TIMED_OUT", "WORKER_WAIT_S",
           "NoWorkers", "Outcome", "Parameter", "SchedulerLost", "Sweep", "SweepError", "SweepFolder",
           "SweepResult", "SweepScene", "SweepStopped", "Task", "connect", "get_scene", "machine_workers",
           "read_table", "run", "run_task", "status", "task_id"]
