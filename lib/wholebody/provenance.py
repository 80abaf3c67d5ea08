"""What made a result: the machine (processor model, cores, memory), the date, the versions and
the numerical kernels. Plans record it (``Trajectory.provenance``), and so do the benchmarks."""

from __future__ import annotations

import os
import platform
import time

import numpy as np

from . import __version__, kernels


def cpu_model() -> str:
    """The processor's model name (Linux: /proc/cpuinfo), else what the platform says."""
    try:
        with open("/proc/cpuinfo") as info:
            return next(line.split(":", 1)[1].strip() for line in info if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def machine() -> dict:
    """The processor model, the cores this process may use, memory [GB], the date, Python,
    numpy and wholebody versions, and the numerical kernels (:func:`wholebody.kernels.summary`)."""


    try:
        memory_gb = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 ** 30, 1)
    except (ValueError, OSError, AttributeError):
        memory_gb = None
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cpu": cpu_model(), "cores": cores, "memory_gb": memory_gb, "date": time.strftime("%Y-%m-%d"),
            "python": platform.python_version(), "numpy": np.__version__, "wholebody": __version__,
            "kernels": kernels.summary()}


def where() -> dict:
    """The machine in brief, for a measured number: processor, cores, date, kernels."""
    found = machine()
    return {key: found[key] for key in ("cpu", "cores", "date", "kernels")}


def of_plan(method: str) -> dict:
    """A plan's provenance: the package version, the solver, the kernels and the processor."""
    found = machine()
    return {"wholebody": found["wholebody"], "method": method, "kernels": found["kernels"],
            "cpu": found["cpu"]}
