"""The package as `pip install .` gives it, outside the repository: a wheel built from the
checkout, installed (not editable) into a fresh virtual environment, run from a folder that is
not the checkout. Its dependencies come from this environment (a path file), so the test checks
what the wheel ships, not the registry."""

import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from wholebody import paths

SHIPPED = ["pyproject.toml", "README.md", "LICENSE", "lib", "data", "homework/source"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(python of a fresh venv with the wheel installed, a working folder outside the checkout)."""
    root = tmp_path_factory.mktemp("install")
    source = root / "source"
    for name in SHIPPED:
        origin = paths.SOURCE_ROOT / name
        if origin.is_dir():
            shutil.copytree(origin, source / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(origin, source / name)
    wheels = root / "wheels"
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                            "-w", str(wheels), str(source)], capture_output=True, text=True, timeout=300)
    assert built.returncode == 0, built.stderr[-3000:]
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (Path(site) / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    wheel = next(wheels.glob("wholebody-*.whl"))
    done = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "-q",
                           str(wheel)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    work = root / "work"
    work.mkdir()
    return python, work, Path(site)


def _run(installed, *argv, code: str | None = None):
    python, work, _ = installed
    command = [str(python), "-c", code] if code is not None else [str(python.parent / "wholebody"), *argv]
    return subprocess.run(command, cwd=work, capture_output=True, text=True, timeout=300)


def test_the_wheel_ships_the_models_and_the_homework(installed):
    done = _run(installed, code=(
        "import wholebody, wholebody.paths as p\n"
        "print(wholebody.__file__)\n"
        "for name in wholebody.available_robots():\n"
        "    robot = wholebody.load_robot(name)\n"
        "    print(name, robot.nq, round(robot.mass, 3), len(robot.contact_points))\n"
        "from wholebody.homework import assignments\n"
        "print(sorted(assignments()))\n"
        "print(p.repository())\n"))
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.splitlines()
    _, _, site = installed
    assert lines[0].startswith(str(site)), "the installed copy, not the checkout, was imported"
    assert lines[1].startswith("atlas 36 175.118") and lines[2].startswith("littledog 18 2.746")
    assert "01_centroidal_momentum" in lines[3] and "05_contact_without_schedule" in lines[3]
    assert lines[4] == "None", "an installed package is not a checkout"


def test_the_installed_command_plans_and_says_what_needs_a_checkout(installed):
    import wholebody

    assert _run(installed, "--version").stdout.strip() == f"wholebody {wholebody.__version__}"
    figures = _run(installed, "figures")
    assert figures.returncode == 2
    assert "running the notebooks needs a checkout of the wholebody repository" in figures.stderr
    listed = _run(installed, "plan", "--help")
    assert listed.returncode == 0 and "littledog walking_trot" in listed.stdout


def test_every_package_folder_is_listed_in_pyproject():
    """pyproject lists the packages by hand (two of them map folders outside lib/): a new
    subpackage must be added there, or the wheel leaves it out."""
    import tomllib

    config = tomllib.loads((paths.SOURCE_ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    lib = paths.SOURCE_ROOT / "lib"
    found = {".".join(p.parent.relative_to(lib).parts) for p in lib.rglob("__init__.py")}
    assert set(config["packages"]) == found | set(config["package-dir"]) - {""}
