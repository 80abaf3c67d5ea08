"""Where the package finds what it ships and what a repository checkout adds.

The robot models and the homework sources are package data (``importlib.resources``), so
an installed package finds them wherever it lives. The notebooks, the committed figures and
the benchmarks belong to a checkout of the repository: :func:`repository` finds it (the
source tree this package runs from, in an editable install, or ``WHOLEBODY_REPOSITORY``).
``WHOLEBODY_FIGURES_DIR`` redirects the figures (the test suite keeps ``figures/`` untouched).
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

from .errors import WholeBodyError

SOURCE_ROOT = Path(__file__).resolve().parents[2]      # the checkout, when run from one


class NoRepositoryError(WholeBodyError, FileNotFoundError):
    """A command that needs a checkout of the repository (its notebooks, its figures) run from
    an installed package."""


def _is_checkout(root: Path) -> bool:
    return (root / "notebooks").is_dir() and (root / "pyproject.toml").is_file()


def repository(required: str | None = None) -> Path | None:
    """The repository checkout: ``WHOLEBODY_REPOSITORY``, or the source tree of an editable
    install. None when there is none; with ``required`` (what needs it) a
    :class:`NoRepositoryError` that says so."""
    given = os.environ.get("WHOLEBODY_REPOSITORY")
    root = Path(given).expanduser().resolve() if given else SOURCE_ROOT
    if _is_checkout(root):
        return root
    if required is None:
        return None
    where = f"WHOLEBODY_REPOSITORY={given} is not" if given else "this installed package is not run from"
    raise NoRepositoryError(f"{required} needs a checkout of the wholebody repository, and {where} one: "
                            f"clone it and run the command there (or set WHOLEBODY_REPOSITORY to the clone)")


def robots_dir() -> Path:
    """The robot models (URDF and JSON), package data."""
    return Path(str(resources.files("wholebody.robots")))


def homework_source_dir() -> Path:
    """The assignments' source notebooks, package data."""
    return Path(str(resources.files("wholebody.homework.source")))


def notebooks_dir() -> Path:
    return repository("running the notebooks") / "notebooks"


def committed_figures_dir() -> Path:
    """``figures/`` of the checkout: the committed figures and plans."""
    return repository("the committed figures") / "figures"


def figures_dir() -> Path:
    """Where notebooks write their figures (``WHOLEBODY_FIGURES_DIR``, else ``figures/`` of the
    checkout); created on first use."""
    given = os.environ.get("WHOLEBODY_FIGURES_DIR")
    path = Path(given) if given else committed_figures_dir()
    path.mkdir(parents=True, exist_ok=True)
    return path


def figure_run() -> bool:
    """True when ``./run figures`` (``wholebody figures``) runs the notebook, False under the
    tests (nbval) and in Jupyter: a notebook whose full figure takes too long for the test
    suite (the monkey-bar sequence) solves a shorter version otherwise and says so."""
    return os.environ.get("WHOLEBODY_FIGURE_RUN") == "1"
