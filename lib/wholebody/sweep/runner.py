"""Running a sweep on Dask: every plan one task on a ``distributed`` cluster (a LocalCluster
sized to the machine by default, or an existing scheduler by address), each record stored as
its task finishes, the records already stored skipped (or, with ``retry_failed``, the failed
ones planned again).

The client polls its tasks every POLL_S seconds, so that it always knows what runs: it writes
``OUT/running.json`` (read by ``wholebody sweep status``), moves the progress clock, and
notices a scheduler that is gone (:class:`SchedulerLost`) or a cluster with no worker for
WORKER_WAIT_S seconds (:class:`NoWorkers`): each ends the sweep with one line, every finished
record kept, and running the same command again resumes it."""

from __future__ import annotations

import importlib.util
import logging
import os
import sys
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from ..display import UpdatingLine
from ..errors import WholeBodyError
from ..trajopt.solvers import check_time_limit
from .record import EVENT_TOPIC, FAILED, TIMED_OUT, failed_record, run_task
from .scenes import SweepError
from .spec import Sweep
from .store import SweepFolder, table, write_table

CONNECT_TIMEOUT = 5.0       # [s], how long to try to reach a scheduler given by address
WORKER_WAIT_S = 60.0        # [s], how long a sweep waits while the cluster has no worker
POLL_S = 1.0                # [s], how often the client looks at its tasks
LOOPBACK = "127.0.0.1"      # where a local cluster's scheduler and dashboard listen


class SweepStopped(WholeBodyError):
    """The cluster, not a plan, ended the sweep: every finished record is kept, and the same
    command resumes it. The command line exits with :attr:`exit_status`."""

    exit_status = 3


class SchedulerLost(SweepStopped):
    """The connection to the Dask scheduler was lost mid-sweep."""


class NoWorkers(SweepStopped):
    """The cluster had no worker for WORKER_WAIT_S seconds."""


@dataclass
class SweepResult:
    """``table``: one row per task of the sweep (pandas); ``ran``: the ids planned by this call;
    ``skipped``: those whose records were already in the folder; ``retried``: those planned
    again (a failed record, or a worker that died under them); ``dashboard``: the Dask
    dashboard's address, when one was running."""

    table: object
    ran: list[str]
    skipped: list[str]
    folder: Path
    table_path: Path
    dashboard: str | None
    retried: list[str] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        """How the sweep's plans ended: converged, not converged, failed (or timed out)."""
        status = self.table["status"] if len(self.table) else []
        failed = sum(s in (FAILED, TIMED_OUT) for s in status)
        converged = int(self.table["converged"].sum()) if len(self.table) else 0
        return {"converged": converged, "not converged": len(self.table) - converged - failed,
                "failed": failed}

    def summary(self) -> str:
        counts = ", ".join(f"{v} {k}" for k, v in self.counts().items())
        retried = f", {len(self.retried)} retried" if self.retried else ""
        return (f"{len(self.table)} plans: {len(self.ran)} planned now, {len(self.skipped)} already in "
                f"{self.folder}; {counts}{retried}")


def machine_workers() -> int:
    """The cores this process may use: the local cluster's default number of workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:      # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextmanager
def _quiet_distributed():
    """Dask's client logs a traceback for every failed reconnect: the sweep says it in one line."""
    loggers = [logging.getLogger(name) for name in ("distributed.client", "distributed.comm",
                                                    "distributed.batched", "distributed.core")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None):
    """A ``distributed.Client``: to the scheduler at ``scheduler`` (or at Dask's configured
    ``scheduler-address``), else to a new LocalCluster of ``workers`` single-threaded worker
    processes (default: :func:`machine_workers`), its scheduler and dashboard on the loopback
    interface, closed on exit."""
    import dask
    from distributed import Client, LocalCluster

    address = scheduler or dask.config.get("scheduler-address", None)
    if address is not None:
        if workers is not None:
            raise SweepError("workers sets the size of a local cluster; with a scheduler address, the "
                             "cluster's own workers run the sweep")
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as e:
            raise SweepError(f"cannot reach the Dask scheduler at {address!r} within {CONNECT_TIMEOUT:g} s "
                             f"({type(e).__name__}: {e})") from e
        try:
            yield client
        finally:
            with _quiet_distributed():
                client.close()
        return
    n = machine_workers() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SweepError(f"workers must be an integer >= 1, got {workers!r}")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host=LOOPBACK,
                           dashboard_address=f"{LOOPBACK}:0", silence_logs=logging.ERROR)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _scheduler_has_bokeh() -> bool:
    return importlib.util.find_spec("bokeh") is not None


def dashboard_link(client) -> str | None:
    """The dashboard's address, when the scheduler runs one (it needs bokeh where the
    scheduler runs; without it the scheduler serves only a page that asks for it)."""
    services = client.scheduler_info().get("services", {})
    if "dashboard" not in services or not client.run_on_scheduler(_scheduler_has_bokeh):
        return None
    return client.dashboard_link


def attempts(client, token: str) -> dict[str, int]:
    """How many times each task of the run ``token`` was started (each start logs an event)."""
    counts: dict[str, int] = {}
    for _, event in client.get_events(EVENT_TOPIC):
        if isinstance(event, dict) and event.get("token") == token:
            counts[event["task"]] = counts.get(event["task"], 0) + 1
    return counts


class _Progress:
    """The sweep's progress: a bar updated in place (a notebook output line, or a terminal's
    stderr), or, in a log (``live`` False), one line per finished task. Both count done,
    running, failed and retried tasks and estimate the time left from the plans finished."""

    def __init__(self, total: int, skipped: int, live: bool):
        self.total, self.skipped, self.live, self.start = total, skipped, live, time.perf_counter()
        self.counts = {"converged": 0, "not converged": 0, "failed": 0}
        self.running = self.retried = 0
        self.line = UpdatingLine(self._text(), live=live)

    def _text(self) -> str:
        done = sum(self.counts.values())
        elapsed = time.perf_counter() - self.start
        left = self.total - self.skipped - done
        eta = f", about {elapsed / done * left:.0f} s left" if done and left else ""
        bar = "#" * round(30 * (self.skipped + done) / self.total)
        counts = ", ".join(f"{v} {k}" for k, v in self.counts.items())
        retried = f", {self.retried} retried" if self.retried else ""
        return (f"sweep [{bar:30s}] {self.skipped + done}/{self.total} plans ({self.skipped} already done; "
                f"{counts}; {self.running} running{retried}), {elapsed:.0f} s{eta}")

    def finished(self, record: dict) -> None:
        key = ("failed" if record["status"] in (FAILED, TIMED_OUT)
               else "converged" if record["converged"] else "not converged")
        self.counts[key] += 1
        if self.live:
            self.line.show(self._text())
        else:
            sys.stderr.write(f"{record['task_id']} {record['status']}; {self._text()}\n")
            sys.stderr.flush()

    def tick(self, running: int, retried: int) -> None:
        self.running, self.retried = running, retried
        if self.live:
            self.line.show(self._text())

    def end(self) -> None:
        self.line.show(self._text(), end=True)


def run(sweep: Sweep, out: str | Path, scheduler: str | None = None, workers: int | None = None,
        progress="auto", client=None, retry_failed: bool = False, task_timeout: float | None = None,
        worker_wait: float = WORKER_WAIT_S) -> SweepResult:
    """Plan every task of ``sweep`` that ``out`` has no record of yet, on Dask, and write the
    table (``out/table.csv`` and ``out/table.parquet``). ``client``: an existing
    ``distributed.Client`` to use (then ``scheduler`` and ``workers`` must be None).
    ``progress``: "auto" (a live bar in a notebook or on a terminal, else a line per finished
    task), True or False. ``retry_failed``: plan again the tasks whose records say they failed
    (an error, a worker that died, a time limit); each new record keeps the earlier ones in its
    ``history``. ``task_timeout`` [s]: each plan's solve stops there, and its record says
    "timed out". ``worker_wait`` [s]: how long the sweep waits while the cluster has no
    worker before it stops with :class:`NoWorkers`."""

    if progress not in ("auto", True, False):
        raise SweepError(f"unknown progress setting {progress!r}; settings: 'auto', True, False")
    if client is not None and (scheduler is not None or workers is not None):
        raise SweepError("give a client, or a scheduler address or a number of workers, not both")
    task_timeout = check_time_limit(task_timeout)
    if not (isinstance(worker_wait, int | float) and worker_wait > 0):
        raise SweepError(f"worker_wait must be a number of seconds > 0, got {worker_wait!r}")
    folder = SweepFolder(out)
    folder.prepare()
    tasks = sweep.tasks()
    folder.write_spec(sweep.as_dict())
    stored = {t.id: folder.done(t.id) for t in tasks}
    again = {t.id for t in tasks if retry_failed and stored[t.id] is not None
             and stored[t.id]["status"] in (FAILED, TIMED_OUT)}
    todo = [t for t in tasks if stored[t.id] is None or t.id in again]
    skipped = [t.id for t in tasks if t not in todo]
    link, retried = None, set(again)
    if todo:
        history = {t.id: history_of(stored[t.id]) for t in todo}
        with _quiet_distributed():
            if client is not None:
                link, restarted = _run_tasks(client, todo, folder, len(tasks), len(skipped), progress,
                                             task_timeout, history, worker_wait)
            else:
                with connect(scheduler, workers) as own:
                    link, restarted = _run_tasks(own, todo, folder, len(tasks), len(skipped), progress,
                                                 task_timeout, history, worker_wait)
        retried |= restarted
    frame = table([folder.done(t.id) for t in tasks], sweep)
    return SweepResult(frame, [t.id for t in todo], skipped, folder.root, write_table(folder, frame), link,
                       sorted(retried))


def history_of(record: dict | None) -> list[dict]:
    """A stored record's attempts, for the record that replaces it: its own history and itself."""
    if record is None:
        return []
    keep = ("status", "error", "message", "attempts", "worker", "wall_s", "finished")
    return list(record.get("history") or []) + [{k: record.get(k) for k in keep}]


def _wait_for_workers(client, wait: float) -> None:
    try:
        client.wait_for_workers(1, timeout=wait)
    except TimeoutError as e:
        address = client.scheduler.address
        raise NoWorkers(f"no Dask worker joined the scheduler at {address} within {wait:g} s: start workers "
                        f"(dask worker {address}) and run the same command again") from e


def _lost(client, done: int, total: int, folder: SweepFolder) -> SchedulerLost:
    return SchedulerLost(f"lost the Dask scheduler at {client.scheduler.address} after {done} of {total} "
                         f"plans of this run; every finished record is kept in {folder.root}: run the same "
                         f"command again to resume")


def _collect(client, future, t, token: str, history: dict) -> tuple[dict, object, dict]:
    """A finished task's record (a failed record when its task raised, e.g. KilledWorker), its
    plan, and every task's attempts so far (OSError or TimeoutError when the scheduler is gone)."""
    try:
        record, plan = future.result()
    except Exception as e:      # noqa: BLE001 - e.g. KilledWorker: still a record
        record = failed_record(t.index, t.id, t.scene, t.params, f"{type(e).__name__}: {e}")
        plan = None
    started = attempts(client, token)
    record["attempts"] = max(1, started.get(t.id, 1))
    record["history"] = history[t.id]
    return record, plan, started


def _run_tasks(client, todo, folder: SweepFolder, total: int, skipped: int, progress, task_timeout,
               history: dict, worker_wait: float) -> tuple[str | None, set]:
    from distributed import as_completed

    _wait_for_workers(client, worker_wait)
    link = dashboard_link(client)
    if link and progress is not False:
        print(f"Dask dashboard: {link}", file=sys.stderr)
    live = (sys.stderr.isatty() if progress == "auto" else True) if progress is not False else False
    bar = _Progress(total, skipped, live) if progress is not False else None
    token = uuid.uuid4().hex
    futures = {client.submit(run_task, t.index, t.id, t.scene, t.params, token, task_timeout,
                             pure=False, key=f"wholebody-plan-{t.id}-{token[:8]}"): t for t in todo}
    finished, started, since_workers = set(), {}, time.perf_counter()
    queue = as_completed(futures)
    try:
        while not queue.is_empty():
            for future in queue.next_batch(block=False):
                t = futures[future]
                if future.status == "cancelled":        # nothing here cancels a task: the scheduler is gone
                    raise _lost(client, len(finished), len(todo), folder)
                try:
                    record, plan, started = _collect(client, future, t, token, history)
                except (OSError, TimeoutError) as e:
                    raise _lost(client, len(finished), len(todo), folder) from e
                folder.write(record, plan)
                finished.add(t.id)
                if bar is not None:
                    bar.finished(record)
            if queue.is_empty():
                break
            time.sleep(POLL_S)
            try:
                started = attempts(client, token)
                workers = len(client.scheduler_info(n_workers=-1).get("workers", {}))
            except (OSError, TimeoutError) as e:
                raise _lost(client, len(finished), len(todo), folder) from e
            if client.status not in ("running", "newly-created"):
                raise _lost(client, len(finished), len(todo), folder)
            running = sorted(set(started) - finished)
            folder.write_running(running, os.getpid())
            if workers:
                since_workers = time.perf_counter()
            elif time.perf_counter() - since_workers > worker_wait:
                raise NoWorkers(f"the Dask cluster at {client.scheduler.address} has had no worker for "
                                f"{worker_wait:g} s, with {len(todo) - len(finished)} plans left; every "
                                f"finished record is kept in {folder.root}: start workers and run the same "
                                f"command again")
            if bar is not None:
                bar.tick(len(running), sum(n > 1 for n in started.values()))
    finally:
        for future in futures:
            future.cancel()
        folder.write_running([], None)
    if bar is not None:
        bar.end()
    return link, {task for task, n in started.items() if n > 1}
