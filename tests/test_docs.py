"""The texts a user reads describe the product: no development history, no machine narration,
a README that fits on a few screens, scene pages that teach the scene, and measured numbers in
one generated page (docs/benchmarks.md) that is what its script writes from the results."""

import json
import re
import subprocess
import sys

import pytest

from wholebody import paths
from wholebody.figures import NOTEBOOKS

ROOT = paths.SOURCE_ROOT
# Development history (sessions, issues) and machine narration (a processor's make) have no place
# in the product's texts; the generated benchmarks page and its results name the machine.
NARRATION = re.compile(r"\bsessions? \d+|\b(this|last|an earlier) session\b|\bissues? (\d+|that asked)"
                       r"|\bIntel\b|\bXeon\b|\bEPYC\b|\bAMD\b", re.IGNORECASE)
GENERATED = {"docs/benchmarks.md"}
TEXT = {".py", ".md", ".ipynb", ".toml", ".txt", ".json", ".cfg", ".sh", ""}


def tracked() -> list[str]:
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout")
    return listed.stdout.split()


def readable(name: str) -> str:
    """The text of a tracked file; a notebook's cell sources only (not its outputs)."""
    path = ROOT / name
    if path.suffix == ".ipynb":
        return "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"])
    return path.read_text(errors="ignore")


def test_no_tracked_text_narrates_development_or_machines():
    offenders = []
    for name in tracked():
        path = ROOT / name
        if (name in GENERATED or name.startswith("benchmarks/results/") or path.suffix not in TEXT
                or not path.is_file() or name == "tests/test_docs.py"):     # it names the machines
            continue
        for i, line in enumerate(readable(name).splitlines(), 1):
            if NARRATION.search(line):
                offenders.append(f"{name}:{i}: {line.strip()[:100]}")
    assert offenders == [], "\n".join(offenders)


def test_the_check_catches_narration():
    # the examples are templates, numbered here, so that this file narrates no development itself
    templates = ("measured in session {}", "as issue {} asked", "on an Intel Xeon, {} cores", "{} AMD EPYC")
    for template in templates:
        line = template.format(7)
        assert NARRATION.search(line), line
    for line in ("the lintel and the beam", "amdahl's law", "the issue of contact"):
        assert not NARRATION.search(line), line


def test_the_readme_is_short_with_a_picture_and_every_notebook():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    pictures = re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)|<img src=\"([^\"]+\.png)\"", text)
    assert pictures and all((ROOT / (a or b)).is_file() for a, b in pictures)
    for nb in NOTEBOOKS:
        assert f"(notebooks/{nb.notebook})" in text, nb.notebook
    assert "doi.org/10.1109/HUMANOIDS.2014" in text and "./run test" in text and "LICENSE" in text


def test_every_relative_link_of_the_readme_and_the_docs_exists():
    broken = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", page.read_text()):
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert broken == []


def test_scene_pages_fit_a_reading():
    for page in sorted((ROOT / "docs" / "scenes").glob("*.md")):
        lines = page.read_text().splitlines()
        assert len(lines) <= 250, f"{page.name}: {len(lines)} lines"
        assert any(line.startswith("## What does not hold yet") for line in lines), page.name


def test_the_benchmarks_page_and_the_readme_table_are_what_the_results_make():
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "report.py"), "--check"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
