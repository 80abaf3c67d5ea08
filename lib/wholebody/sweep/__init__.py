"""Parameter sweeps on Dask: many plans at once, on one machine or a cluster, with nothing lost.

A :class:`Sweep` is a scene (:data:`SCENES`: its parameters, their types, defaults and
meanings) and a grid or list of parameter sets. :func:`run` plans each set as one task on a
``distributed`` cluster (a LocalCluster sized to the machine, or a scheduler by address), and
stores each task's record (:data:`RECORD_FIELDS`) and plan as it finishes, atomically, in the
output folder (:mod:`.store`); running again with the same folder skips what is stored, so an
interrupted sweep resumes. A plan that raises or does not converge still yields its record,
with the reason; a task whose worker died is retried by the scheduler, and its record counts
the attempts. The schema and the commands: ``docs/sweeps.md``."""

from .record import RECORD_FIELDS, run_task
from .runner import CONNECT_TIMEOUT, SweepResult, connect, machine_workers, run
from .scenes import SCENES, Outcome, Parameter, SweepError, SweepScene, get_scene
from .spec import Sweep, Task, task_id
from .store import SweepFolder, read_table

__all__ = ["CONNECT_TIMEOUT", "RECORD_FIELDS", "SCENES", "Outcome", "Parameter", "Sweep", "SweepError",
           "SweepFolder", "SweepResult", "SweepScene", "Task", "connect", "get_scene", "machine_workers",
           "read_table", "run", "run_task", "task_id"]
