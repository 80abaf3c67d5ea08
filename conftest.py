"""Test-session set-up shared by tests/ and the notebooks run under nbval.

Figures written while testing go to a temporary folder, so a test run leaves figures/
as committed (``./run figures`` is what regenerates figures/).
"""

import os
import tempfile

import pytest

if "WHOLEBODY_FIGURES_DIR" not in os.environ:
    os.environ["WHOLEBODY_FIGURES_DIR"] = tempfile.mkdtemp(prefix="wholebody-figures-")

# The files that take longest, longest first, with their seconds in a clean run of the suite on
# 2 cores (`./run test --durations=60`, session 18 on an AMD EPYC: 17 min 36 s; the two notebooks
# on top as an Intel Xeon ran them in session 20, where the doorway's seeds had cut it from ~430 s
# and the monkey bars took ~250 s, ~390 s on the AMD machine). `./run test` hands whole files
# to the workers in collection order (`--dist loadfile --no-loadscope-reorder`); pytest-xdist's
# own order, the files with the most tests first, handed out the notebooks (a few cells each)
# last: in session 17 the doorway's 13 minutes started 13 minutes in and ran alone to the end.
LONGEST_FIRST = (
    "notebooks/07_monkey_bars.ipynb",       # ~250 s
    "notebooks/06_atlas_door.ipynb",        # ~200 s: the stride and the doorway's continuation
    "tests/test_homework.py",               # ~190 s
    "tests/test_sweep.py",                  # ~150 s
    "notebooks/09_sweeps.ipynb",            # ~115 s
    "notebooks/04_littledog_gaits.ipynb",   # ~115 s
    "tests/test_trajopt.py",                # ~110 s
    "notebooks/05_atlas_running.ipynb",     # ~90 s
    "notebooks/08_salmon_ladder.ipynb",     # ~85 s
    "tests/test_atlas_running.py",          # ~60 s
    "tests/test_ik.py",                     # ~25 s
)


@pytest.hookimpl(trylast=True)      # after pytest's own reordering by fixture
def pytest_collection_modifyitems(config, items):
    """The files of LONGEST_FIRST first, in its order; the others after, as collected (a stable
    sort: the tests of a file keep their order)."""
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = config.rootpath
    items.sort(key=lambda item: rank.get(item.path.relative_to(root).as_posix(), len(rank)))
