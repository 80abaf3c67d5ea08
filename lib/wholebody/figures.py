"""Regenerating the figures: each figure is made by a notebook, which stays the single
source. This module lists the notebooks and what they write, and executes them."""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import matplotlib.image as mpimg

from . import paths
from .errors import UnknownNameError
from .provenance import where
from .trajectory import Trajectory


@dataclass(frozen=True)
class FigureNotebook:
    name: str          # short name for --only
    notebook: str      # file in notebooks/
    outputs: tuple[str, ...]  # files it writes into figures/
    about: str         # what it teaches
    timed: tuple[str, ...] = ()     # outputs that show wall-clock times: --check does not compare them
    paper: str = ""    # the paper's figure it makes


NOTEBOOKS = (
    FigureNotebook("robots", "01_robots_and_centroidal_momentum.ipynb",
                   ("01_atlas_nominal.png", "01_littledog_home.png", "01_littledog_momentum.png",
                    "01_littledog_motion.html", "01_atlas_static_stance.png"),
                   "the robots, the centroidal momentum matrix A(q) by hand, inverse dynamics of a stance"),
    FigureNotebook("fig2", "02_inverse_kinematics.ipynb", ("fig2_ik.png",),
                   "inverse kinematics: regions, a box, a gaze cone, an orientation, collision avoidance",
                   paper="Fig. 2"),
    FigureNotebook("fig1", "03_contact_wrenches.ipynb", ("fig1_contact_wrenches.png",),
                   "contact wrenches and the rate of centroidal momentum, checked with DART", paper="Fig. 1"),
    FigureNotebook("gaits", "04_littledog_gaits.ipynb",
                   ("04_walking_trot_plan.png", "04_walking_trot_snapshots.png", "04_running_trot_plan.png",
                    "fig7_running_trot.png", "04_rotary_gallop_plan.png", "04_rotary_gallop_snapshots.png",
                    "04_bound_plan.png", "04_bound_snapshots.png", "04_running_trot.html",
                    "04_walking_trot.npz",
                    "04_running_trot.npz", "04_rotary_gallop.npz", "04_bound.npz"),
                   "trajectory optimization step by step: SCP, IPOPT, the plan certificate, four gaits",
                   paper="Fig. 7"),
    FigureNotebook("fig3", "05_atlas_running.ipynb",
                   ("fig3_atlas_running.png", "05_atlas_running_panels.png", "05_atlas_running_plan.png",
                    "05_atlas_running.html", "05_atlas_running.npz"),
                   "a humanoid: heel-toe contact, flight, gaze, collision, joint torques within limits",
                   paper="Fig. 3"),
    FigureNotebook("fig4", "06_atlas_door.ipynb",
                   ("fig4_atlas_door.png", "06_atlas_door_clearance.png", "06_atlas_door.html",
                    "06_atlas_door.npz"),
                   "obstacles and a continuation: through a doorway under a beam, collision between knots",
                   paper="Fig. 4"),
    FigureNotebook("fig5", "07_monkey_bars.ipynb",
                   ("fig5_monkey_bars.png", "07_monkey_bars_panels.png", "07_landing_contacts.png",
                    "07_hand_wrenches.png", "07_monkey_bars.html", "07_monkey_bars.npz"),
                   "grasp wrenches, a static fixed point, contacts decided by complementarity",
                   paper="Fig. 5"),
    FigureNotebook("fig6", "08_salmon_ladder.ipynb",
                   ("fig6_salmon_ladder.png", "08_salmon_ladder_panels.png", "08_bar_loop_torques.png",
                    "08_bar_forces.png", "08_salmon_ladder.html", "08_salmon_ladder.npz"),
                   "a loose bar thrown between rungs: contact points carried by the hands", paper="Fig. 6"),
    FigureNotebook("sweeps", "09_sweeps.ipynb", ("09_sweep_running_trot.png",),
                   "parameter sweeps on Dask: the running trot at six speeds, cost of transport",
                   timed=("09_sweep_running_trot.png",)),
    FigureNotebook("replay", "10_replay.ipynb",
                   ("10_replay_errors.png", "10_walking_trot_torques.png", "10_walking_trot_replay.html"),
                   "plans replayed in DART's simulator under a whole-body QP controller"),
)


def select(only: str | None) -> list[FigureNotebook]:
    """Notebooks to run: all, or the one whose name, notebook file or stem, number ("04" or
    "4") or one of whose outputs matches ``only``."""
    if only is None:
        return list(NOTEBOOKS)
    for nb in NOTEBOOKS:
        stem = Path(nb.notebook).stem
        number = stem.split("_")[0]
        if only in (nb.name, nb.notebook, stem, number, number.lstrip("0")) or only in nb.outputs:
            return [nb]
    names = ([nb.name for nb in NOTEBOOKS] + [Path(nb.notebook).stem for nb in NOTEBOOKS]
             + [o for nb in NOTEBOOKS for o in nb.outputs])
    raise UnknownNameError("figure", only, names)


class CellProgress:
    """Prints one line per code cell as it finishes: its number, its first line, its time."""

    def __init__(self, book, out=None):
        self.out = out or sys.stdout
        self.code = [i for i, c in enumerate(book.cells) if c.cell_type == "code"]
        self.started = time.perf_counter()

    def start(self, cell, cell_index, **_):
        self.started = time.perf_counter()

    def done(self, cell, cell_index, **_):
        first = next((ln for ln in cell.source.splitlines() if ln.strip() and not ln.startswith("#")), "")
        number = self.code.index(cell_index) + 1 if cell_index in self.code else "?"
        self.out.write(f"      cell {number}/{len(self.code)} {time.perf_counter() - self.started:6.1f} s  "
                       f"{first[:70]}\n")
        self.out.flush()


def run_notebook(nb: FigureNotebook, figures: Path, save_notebook: bool = False,
                 timeout_s: int = 3600, progress: bool = False) -> float:
    """Execute one notebook top to bottom with figures going to ``figures``; returns seconds.
    With ``save_notebook`` the executed notebook (with outputs) replaces the source file;
    with ``progress`` a line per code cell is printed as it finishes."""

    # here, not at the top: nbformat's schema validators take seconds to import, which every
    # other command of the command line (it imports this module) would wait for
    import nbformat
    from nbclient import NotebookClient

    path = paths.notebooks_dir() / nb.notebook
    book = nbformat.read(path, as_version=4)
    previous = os.environ.get("WHOLEBODY_FIGURES_DIR")
    os.environ["WHOLEBODY_FIGURES_DIR"] = str(figures)
    os.environ["WHOLEBODY_FIGURE_RUN"] = "1"          # paths.figure_run()
    start = time.perf_counter()
    try:
        hooks = {}
        if progress:
            cells = CellProgress(book)
            hooks = {"on_cell_start": cells.start, "on_cell_executed": cells.done}
        NotebookClient(book, timeout=timeout_s, kernel_name="python3",
                       extra_arguments=["--IPKernelApp.log_level=ERROR"],  # a local kernel: no TCP warning
                       resources={"metadata": {"path": str(path.parent)}}, **hooks).execute()
    finally:
        os.environ.pop("WHOLEBODY_FIGURE_RUN", None)
        if previous is None:
            os.environ.pop("WHOLEBODY_FIGURES_DIR", None)
        else:
            os.environ["WHOLEBODY_FIGURES_DIR"] = previous
    if save_notebook:
        for cell in book.cells:  # timestamps would make every re-run a diff
            cell.metadata.pop("execution", None)
        nbformat.write(book, path)
    return time.perf_counter() - start


def record_times(times: dict[str, float]) -> Path:
    """Merge notebooks' run times [s] (by name) into ``benchmarks/results/notebooks.json`` of the
    checkout, with the machine they ran on; returns the file (``./run bench --report`` reads it)."""


    path = paths.repository("recording the notebooks' times") / "benchmarks" / "results" / "notebooks.json"
    rows = json.loads(path.read_text())["rows"] if path.is_file() else {}
    rows.update({name: {"seconds": round(seconds, 1), "machine": where()} for name, seconds in times.items()})
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"rows": rows}, indent=1, sort_keys=True) + "\n")
    return path


# --check: a regenerated figure counts as the same as the committed one within these
PIXEL_DIFFERENCE = 0.1      # a pixel differs when a channel moves by more than this (0..1)
PIXEL_FRACTION = 0.005      # ... and a picture differs when more than this fraction of pixels do
PLAN_DIFFERENCE = 1e-6      # a plan differs when a value of q, v or a force moves by more than this


@dataclass(frozen=True)
class Difference:
    name: str
    same: bool
    detail: str


def compare_output(new: Path, old: Path) -> Difference:
    """One regenerated output against the committed one, by its kind (.png, .npz, .html)."""
    if not old.is_file():
        return Difference(new.name, False, "no committed file to compare with")
    if new.suffix == ".png":
        a, b = mpimg.imread(new)[..., :3], mpimg.imread(old)[..., :3]
        if a.shape != b.shape:
            return Difference(new.name, False,
                              f"size {a.shape[1]}x{a.shape[0]} against {b.shape[1]}x{b.shape[0]}")
        moved = (abs(a - b).max(axis=2) > PIXEL_DIFFERENCE).mean()
        return Difference(new.name, moved <= PIXEL_FRACTION,
                          f"{100 * moved:.3f} % of pixels differ by > {PIXEL_DIFFERENCE} "
                          f"(largest {abs(a - b).max():.2f})")
    if new.suffix == ".npz":
        a, b = Trajectory.load(new), Trajectory.load(old)
        if a.q.shape != b.q.shape or set(a.forces) != set(b.forces):
            return Difference(new.name, False,
                              f"{a.num_knots} knots against {b.num_knots}, or other contacts")
        moved = max([float(abs(a.q - b.q).max()), float(abs(a.v - b.v).max()), float(abs(a.t - b.t).max())]
                    + [float(abs(a.forces[k] - b.forces[k]).max()) for k in a.forces])
        return Difference(new.name, moved <= PLAN_DIFFERENCE,
                          f"largest change of t, q, v, forces {moved:.2e}")
    same = new.read_bytes() == old.read_bytes()
    return Difference(new.name, same, "identical bytes" if same else
                      f"bytes differ ({new.stat().st_size} against {old.stat().st_size})")


def compare_outputs(notebooks, new_dir: Path, old_dir: Path) -> list[Difference]:
    """Every output against the committed one; a timed output (it shows solve times) only
    for being there."""
    return [Difference(name, (new_dir / name).is_file(), "shows wall-clock times: not compared")
            if name in nb.timed else compare_output(new_dir / name, old_dir / name)
            for nb in notebooks for name in nb.outputs]
