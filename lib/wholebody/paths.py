"""Where the project's data, notebooks and figures live.

The package is installed in editable mode from the repository (``./run setup``), so the
repository root is two levels above this file. ``WHOLEBODY_FIGURES_DIR`` redirects the
figures (the test suite uses it to keep ``figures/`` untouched).
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def data_dir() -> Path:
    """``data/`` of the repository (robot models live in ``data/robots``)."""
    return Path(os.environ.get("WHOLEBODY_DATA_DIR", REPO_ROOT / "data"))


def robots_dir() -> Path:
    return data_dir() / "robots"


def notebooks_dir() -> Path:
    return REPO_ROOT / "notebooks"


def figures_dir() -> Path:
    """Where notebooks write their figures; created on first use."""
    path = Path(os.environ.get("WHOLEBODY_FIGURES_DIR", REPO_ROOT / "figures"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def figure_run() -> bool:
    """True when ``./run figures`` (``wholebody figures``) runs the notebook, False under the
    tests (nbval) and in Jupyter: a notebook whose full figure takes too long for the test
    suite (the monkey-bar sequence) solves a shorter version otherwise and says so."""
    return os.environ.get("WHOLEBODY_FIGURE_RUN") == "1"
