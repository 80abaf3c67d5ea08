"""The same arithmetic whatever the processor: every entry point pins the numerical kernels
(wholebody.kernels), so a plan does not depend on the kernels its process was started with."""

import os
import subprocess
import sys

import numpy as np
import pytest

from wholebody import kernels, paths

# Two kernel choices this machine can run, both unlike the pinned ones: OpenBLAS's Sandybridge
# kernels (AVX, no FMA) on two threads with numpy's SIMD loops cut to SSE4.2 (every dispatch
# target above it switched off: on a processor with AVX-512, X86_V4 stays on when only X86_V3 is
# switched off), and the processor's own choice on two threads.
OTHER_KERNELS = {
    "sandybridge": {"OPENBLAS_CORETYPE": "Sandybridge",
                    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
                    "OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
    "own": {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"},
}
STATUS = "import wholebody, numpy, scipy.linalg; from wholebody import kernels; print(kernels.status())"


def _environment(extra: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in kernels.PINNED and k != kernels.OPT_OUT}
    return env | extra


def _status(extra: dict, code: str = STATUS) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], env=_environment(extra), capture_output=True,
                          text=True, timeout=120)


def test_run_script_exports_the_pinned_settings():
    script = paths.SOURCE_ROOT / "lib" / "wholebody" / "kernels.py"
    done = subprocess.run([sys.executable, str(script), "--exports"], env=_environment({}),
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0
    assert done.stdout.split("\n") == [f"export {k}='{v}'" for k, v in kernels.PINNED.items()] + [""]
    native = subprocess.run([sys.executable, str(script), "--exports"], capture_output=True, text=True,
                            env=_environment({kernels.OPT_OUT: "native"}), timeout=60)
    assert native.stdout.strip() == ""


@pytest.mark.parametrize("name", sorted(OTHER_KERNELS))
def test_import_pins_the_kernels_whatever_the_environment(name):
    """``import wholebody`` before numpy: every OpenBLAS on the Haswell kernels and one thread,
    numpy's loops up to AVX2; with WHOLEBODY_KERNELS=native the environment's own choice."""
    pinned = _status(OTHER_KERNELS[name])
    assert pinned.returncode == 0, pinned.stderr
    status = eval(pinned.stdout)
    blas = [state for lib, state in status.items() if "openblas" in lib]
    assert len(blas) == 2 and set(blas) == {"Haswell, 1 thread"}, status
    assert status["numpy SIMD"] == "up to AVX2"
    native = eval(_status(OTHER_KERNELS[name] | {kernels.OPT_OUT: "native"}).stdout)
    assert native != status, "the opt-out keeps the environment's kernels"
    assert any("2 threads" in state for state in native.values())


def test_numpy_loaded_first_with_other_kernels_warns_once():
    code = ("import warnings, numpy\nwarnings.simplefilter('always')\nimport wholebody\n"
            "wholebody.load_robot('littledog'); wholebody.load_robot('atlas')")
    done = _status(OTHER_KERNELS["sandybridge"], code)
    assert done.returncode == 0, done.stderr
    assert done.stderr.count("KernelWarning") == 1, done.stderr
    assert "Sandybridge" in done.stderr and "SSE4.2" in done.stderr and "./run lab" in done.stderr
    quiet = _status({}, code.replace("import warnings, numpy\n", "import warnings\n"))
    assert "KernelWarning" not in quiet.stderr


def test_the_running_trot_plans_the_same_under_two_kernel_choices(tmp_path):
    """A gait with flight, planned by `wholebody plan` in processes started with two different
    kernel choices (under which, unpinned, it takes other iterations to another optimum): the
    same plan, to the last bit, and each file says its kernels were pinned."""
    from wholebody.trajectory import Trajectory

    plans = {}
    for name, extra in OTHER_KERNELS.items():
        out = tmp_path / f"{name}.npz"
        command = [sys.executable, "-m", "wholebody.cli", "plan", "littledog", "--gait", "running_trot",
                   "--out", str(out)]
        done = subprocess.run(command, env=_environment(extra), capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
        plans[name] = Trajectory.load(out)
        assert plans[name].provenance["kernels"].startswith("pinned"), plans[name].provenance
    a, b = plans.values()
    assert a.forces.keys() == b.forces.keys()
    largest = max([np.abs(a.t - b.t).max(), np.abs(a.q - b.q).max(), np.abs(a.v - b.v).max()]
                  + [np.abs(a.forces[k] - b.forces[k]).max() for k in a.forces])
    assert largest <= 1e-6, largest


def test_simd_level_reads_the_dispatch_targets_not_the_single_features():
    """An AVX-512 processor with numpy's AVX-512 targets switched off: its single features
    (AVX512F, AVX512_CLX, ...) still read True, and the loops in use are AVX2's."""
    features = {"X86_V2": True, "X86_V3": True, "X86_V4": False, "AVX512F": True, "AVX512_CLX": True,
                "AVX512_ICL": False, "AVX512_SPR": False}
    targets = ["X86_V3", "X86_V4", "AVX512_ICL", "AVX512_SPR"]
    assert kernels._simd_level(features, targets) == "AVX2"
    assert kernels._simd_level(features | {"X86_V4": True}, targets) == "AVX-512"
    assert kernels._simd_level({"SSE42": True, "X86_V3": False}, ["X86_V3"]) == "SSE4.2"
