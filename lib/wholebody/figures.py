"""Regenerating the figures: each figure is made by a notebook, which stays the single
source. This module lists the notebooks and what they write, and executes them."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

from . import paths
from .errors import UnknownNameError


@dataclass(frozen=True)
class FigureNotebook:
    name: str          # short name for --only
    notebook: str      # file in notebooks/
    outputs: tuple[str, ...]  # files it writes into figures/
    about: str


NOTEBOOKS = (
    FigureNotebook("robots", "01_robots_and_centroidal_momentum.ipynb",
                   ("01_atlas_nominal.png", "01_littledog_home.png", "01_littledog_momentum.png",
                    "01_littledog_motion.html", "01_atlas_static_stance.png"),
                   "the robots, centroidal momentum, inverse dynamics on a static stance"),
    FigureNotebook("fig2", "02_inverse_kinematics.ipynb", ("fig2_ik.png",),
                   "Fig. 2: inverse kinematics with regions, a box, a gaze cone, an orientation, collisions"),
    FigureNotebook("fig1", "03_contact_wrenches.ipynb", ("fig1_contact_wrenches.png",),
                   "Fig. 1: contact wrenches and the rate of centroidal momentum, checked with DART"),
    FigureNotebook("gaits", "04_littledog_gaits.ipynb",
                   ("04_walking_trot_plan.png", "04_walking_trot_snapshots.png", "04_running_trot_plan.png",
                    "fig7_running_trot.png", "04_rotary_gallop_plan.png", "04_rotary_gallop_snapshots.png",
                    "04_bound_plan.png", "04_bound_snapshots.png"),
                   "Fig. 7: LittleDog's four gaits planned and verified with DART; running-trot snapshots"),
)


def select(only: str | None) -> list[FigureNotebook]:
    """Notebooks to run: all, or the one whose name, notebook file or an output matches."""
    if only is None:
        return list(NOTEBOOKS)
    for nb in NOTEBOOKS:
        if only in (nb.name, nb.notebook, Path(nb.notebook).stem) or only in nb.outputs:
            return [nb]
    names = [nb.name for nb in NOTEBOOKS] + [o for nb in NOTEBOOKS for o in nb.outputs]
    raise UnknownNameError("figure", only, names)


def run_notebook(nb: FigureNotebook, figures: Path, save_notebook: bool = False,
                 timeout_s: int = 3600) -> float:
    """Execute one notebook top to bottom with figures going to ``figures``; returns seconds.
    With ``save_notebook`` the executed notebook (with outputs) replaces the source file."""
    import nbformat
    from nbclient import NotebookClient

    path = paths.notebooks_dir() / nb.notebook
    book = nbformat.read(path, as_version=4)
    previous = os.environ.get("WHOLEBODY_FIGURES_DIR")
    os.environ["WHOLEBODY_FIGURES_DIR"] = str(figures)
    start = time.perf_counter()
    try:
        NotebookClient(book, timeout=timeout_s, kernel_name="python3",
                       extra_arguments=["--IPKernelApp.log_level=ERROR"],  # a local kernel: no TCP warning
                       resources={"metadata": {"path": str(path.parent)}}).execute()
    finally:
        if previous is None:
            os.environ.pop("WHOLEBODY_FIGURES_DIR", None)
        else:
            os.environ["WHOLEBODY_FIGURES_DIR"] = previous
    if save_notebook:
        for cell in book.cells:  # timestamps would make every re-run a diff
            cell.metadata.pop("execution", None)
        nbformat.write(book, path)
    return time.perf_counter() - start
