"""Test-session set-up shared by tests/ and the notebooks run under nbval.

Figures written while testing go to a temporary folder, so a test run leaves figures/
as committed (``./run figures`` is what regenerates figures/). At the end, the plans the
notebooks wrote there are compared with the committed ones: a plan that moved is a figure
that does not reproduce, and the run fails, naming it.
"""

import os
import tempfile
from pathlib import Path

import pytest

if "WHOLEBODY_FIGURES_DIR" not in os.environ:
    os.environ["WHOLEBODY_FIGURES_DIR"] = tempfile.mkdtemp(prefix="wholebody-figures-")

# The files that take longest, longest first (`./run test --durations=60` lists them). `./run
# test` hands whole files to the workers in collection order (`--dist loadfile
# --no-loadscope-reorder`); pytest-xdist's own order, the files with the most tests first, would
# hand out the long notebooks (a few cells each) last, and the suite would end with one of them
# running alone.
LONGEST_FIRST = (
    "notebooks/04_littledog_gaits.ipynb",
    "notebooks/09_sweeps.ipynb",
    "notebooks/07_monkey_bars.ipynb",
    "notebooks/06_atlas_door.ipynb",
    "notebooks/08_salmon_ladder.ipynb",
    "tests/test_homework.py",
    "tests/test_sweep.py",
    "tests/test_trajopt.py",
    "notebooks/05_atlas_running.ipynb",
    "tests/test_atlas_running.py",
    "tests/test_kernels.py",
    "tests/test_ik.py",
)


@pytest.hookimpl(trylast=True)      # after pytest's own reordering by fixture
def pytest_collection_modifyitems(config, items):
    """The files of LONGEST_FIRST first, in its order; the others after, as collected (a stable
    sort: the tests of a file keep their order)."""
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = config.rootpath
    items.sort(key=lambda item: rank.get(item.path.relative_to(root).as_posix(), len(rank)))


MOVED = pytest.StashKey[list]()     # (notebook, Difference) of each committed plan not reproduced


@pytest.hookimpl(tryfirst=True)
def pytest_sessionfinish(session, exitstatus):
    """The plans (figures/*.npz) that the notebooks wrote under the tests against the committed
    ones (:func:`wholebody.figures.compare_output`, within PLAN_DIFFERENCE); any that moved fail
    the run (on the controller, once every worker is done, and only a run that passed)."""
    if hasattr(session.config, "workerinput") or exitstatus != 0:
        return
    from wholebody import figures, paths

    written = Path(os.environ["WHOLEBODY_FIGURES_DIR"])
    moved = [(nb.name, difference) for nb in figures.NOTEBOOKS for name in nb.outputs
             if name.endswith(".npz") and (written / name).is_file()
             and not (difference := figures.compare_output(written / name,
                                                          paths.committed_figures_dir() / name)).same]
    session.config.stash[MOVED] = moved
    if moved:
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    moved = config.stash.get(MOVED, [])
    if moved:
        terminalreporter.section("committed plans that the notebooks did not reproduce", red=True)
        for name, difference in moved:
            terminalreporter.write_line(f"figures/{difference.name}: {difference.detail}; "
                                        f"`./run figures --only {name}` regenerates it")
