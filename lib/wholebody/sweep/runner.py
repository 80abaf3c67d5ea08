"""Running a sweep on Dask: every plan one task on a ``distributed`` cluster (a LocalCluster
sized to the machine by default, or an existing scheduler by address), each record stored as
its task finishes, the records already stored skipped."""

from __future__ import annotations

import logging
import os
import sys
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..display import UpdatingLine
from .record import EVENT_TOPIC, failed_record, run_task
from .scenes import SweepError
from .spec import Sweep
from .store import SweepFolder, table, write_table

CONNECT_TIMEOUT = 5.0       # [s], how long to try to reach a scheduler given by address


@dataclass
class SweepResult:
    """``table``: one row per task of the sweep (pandas); ``ran``: the ids planned by this call;
    ``skipped``: those whose records were already in the folder; ``dashboard``: the Dask
    dashboard's address, when one was running."""

    table: object
    ran: list[str]
    skipped: list[str]
    folder: Path
    table_path: Path
    dashboard: str | None


def machine_workers() -> int:
    """The cores this process may use: the local cluster's default number of workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:      # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None):
    """A ``distributed.Client``: to the scheduler at ``scheduler`` (or at Dask's configured
    ``scheduler-address``), else to a new LocalCluster of ``workers`` single-threaded worker
    processes (default: :func:`machine_workers`), closed on exit."""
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
            client.close()
        return
    n = machine_workers() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SweepError(f"workers must be an integer >= 1, got {workers!r}")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=":0", silence_logs=logging.ERROR)
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _scheduler_has_bokeh() -> bool:
    import importlib.util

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
    """The sweep's progress bar (a notebook output line, or a line on stderr)."""

    def __init__(self, total: int, skipped: int, live):
        self.total, self.skipped, self.start = total, skipped, time.perf_counter()
        self.counts = {"converged": 0, "not converged": 0, "failed": 0}
        self.line = UpdatingLine(self._text(), live=live)

    def _text(self) -> str:
        done = self.skipped + sum(self.counts.values())
        bar = "#" * round(30 * done / self.total)
        counts = ", ".join(f"{v} {k}" for k, v in self.counts.items())
        return (f"sweep [{bar:30s}] {done}/{self.total} plans ({self.skipped} already done; {counts}), "
                f"{time.perf_counter() - self.start:.0f} s")

    def update(self, record: dict, end: bool = False) -> None:
        if record is not None:
            key = ("failed" if record["status"] == "failed"
                   else "converged" if record["converged"] else "not converged")
            self.counts[key] += 1
        self.line.show(self._text(), end)


def run(sweep: Sweep, out: str | Path, scheduler: str | None = None, workers: int | None = None,
        progress="auto", client=None) -> SweepResult:
    """Plan every task of ``sweep`` that ``out`` has no record of yet, on Dask, and write the
    table (``out/table.csv``). ``client``: an existing ``distributed.Client`` to use (then
    ``scheduler`` and ``workers`` must be None). ``progress``: "auto" (a live bar in a notebook
    or on a terminal, else a start and an end line), True or False."""
    if progress not in ("auto", True, False):
        raise SweepError(f"unknown progress setting {progress!r}; settings: 'auto', True, False")
    if client is not None and (scheduler is not None or workers is not None):
        raise SweepError("give a client, or a scheduler address or a number of workers, not both")
    folder = SweepFolder(out)
    folder.prepare()
    tasks = sweep.tasks()
    folder.write_spec(sweep.as_dict())
    todo = [t for t in tasks if folder.done(t.id) is None]
    skipped = [t.id for t in tasks if t not in todo]
    link = None
    if todo:
        if client is not None:
            link = _run_tasks(client, todo, folder, len(tasks), len(skipped), progress)
        else:
            with connect(scheduler, workers) as own:
                link = _run_tasks(own, todo, folder, len(tasks), len(skipped), progress)
    frame = table([folder.done(t.id) for t in tasks])
    return SweepResult(frame, [t.id for t in todo], skipped, folder.root, write_table(folder, frame), link)


def _run_tasks(client, todo, folder: SweepFolder, total: int, skipped: int, progress) -> str | None:
    from distributed import as_completed

    link = dashboard_link(client)
    if link and progress is not False:
        print(f"Dask dashboard: {link}", file=sys.stderr)
    live = (sys.stderr.isatty() if progress == "auto" else True) if progress is not False else False
    bar = _Progress(total, skipped, live) if progress is not False else None
    token = uuid.uuid4().hex
    futures = {client.submit(run_task, t.index, t.id, t.scene, t.params, token, pure=False,
                             key=f"wholebody-plan-{t.id}-{token[:8]}"): t for t in todo}
    try:
        for future in as_completed(futures):
            t = futures[future]
            try:
                record, plan = future.result()
            except Exception as e:      # noqa: BLE001 - e.g. KilledWorker: still a record
                record = failed_record(t.index, t.id, t.scene, t.params, f"{type(e).__name__}: {e}")
                plan = None
            record["attempts"] = max(1, attempts(client, token).get(t.id, 1))
            folder.write(record, plan)
            if bar is not None:
                bar.update(record)
    finally:
        for future in futures:
            future.cancel()
    if bar is not None:
        bar.update(None, end=True)
    return link
