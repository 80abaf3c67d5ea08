"""The same arithmetic on every processor.

numpy's and SciPy's OpenBLAS (and IPOPT's, inside its wheel) pick their kernels for the
processor they run on, numpy picks its own SIMD loops the same way, and a BLAS with several
threads splits its sums by thread. Each choice rounds sums differently, and a sequential
solver's path through a problem with several local optima follows the last digit: the same
bound, planned on a processor with AVX-512 and on one without, ends in different optima. So
every entry point of this package (the ``wholebody`` command, ``./run figures``, ``./run
test``, ``./run lab``, the sweeps' worker processes) runs with the kernels of :data:`PINNED`:

* ``OPENBLAS_CORETYPE=Haswell``: the AVX2/FMA kernels, which every x86-64 processor of the
  last decade can run;
* numpy's SIMD dispatch limited to AVX2 (its AVX-512 loops switched off);
* one BLAS and OpenMP thread.

These settings are environment variables read once, when a library loads. ``import wholebody``
sets them (:func:`pin`) before it imports numpy, so that the process and every process it
starts (a notebook kernel, a Dask worker) use them. A program that imported numpy first keeps
the kernels it was started with: :func:`check` then warns once, and :func:`status` says which
kernels are loaded. ``WHOLEBODY_KERNELS=native`` leaves the processor's own choice.

This file is also a script (it imports nothing of the package): ``python kernels.py
--exports`` prints the settings as shell ``export`` lines, which ``./run`` evaluates.
"""

from __future__ import annotations

import os
import sys
import warnings

OPT_OUT = "WHOLEBODY_KERNELS"        # "native": keep the processor's own kernels
CORE = "Haswell"

# numpy 2.4 names its x86 dispatch groups X86_V2/V3/V4; earlier releases named the features.
_AVX512_GROUPS = "X86_V4 AVX512_ICL AVX512_SPR"
_AVX512_FEATURES = ("AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL "
                    "AVX512_SPR")


def _numpy_at_least_2_4() -> bool:
    from importlib.metadata import PackageNotFoundError, version

    try:
        major, minor = (int(part) for part in version("numpy").split(".")[:2])
    except (PackageNotFoundError, ValueError):
        return True
    return (major, minor) >= (2, 4)


def pinned_environment() -> dict[str, str]:
    """The environment variables that pin the kernels."""
    return {
        "OPENBLAS_CORETYPE": CORE,
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "NPY_DISABLE_CPU_FEATURES": _AVX512_GROUPS if _numpy_at_least_2_4() else _AVX512_FEATURES,
    }


PINNED = pinned_environment()


def native() -> bool:
    """True when the user asked for the processor's own kernels (``WHOLEBODY_KERNELS=native``)."""
    return os.environ.get(OPT_OUT, "").strip().lower() == "native"


def pin() -> bool:
    """Set :data:`PINNED` in ``os.environ`` (unless ``WHOLEBODY_KERNELS=native``). Returns
    True when numpy was not yet imported, so that this process uses them too."""
    if native():
        return "numpy" not in sys.modules
    os.environ.update(PINNED)
    return "numpy" not in sys.modules


def _openblas_libraries() -> list[str]:
    """Paths of the OpenBLAS libraries loaded in this process (Linux: /proc/self/maps)."""
    try:
        with open("/proc/self/maps") as maps:
            paths = {line.split()[-1] for line in maps if "openblas" in line.lower() and "/" in line}
    except OSError:
        return []
    return sorted(paths)


def _openblas_functions(path: str):
    """(get_corename, get_num_threads, set_num_threads) of one loaded OpenBLAS, whatever its
    symbol prefix, or None."""
    import ctypes

    try:
        lib = ctypes.CDLL(path)
    except OSError:
        return None
    for prefix, suffix in (("scipy_openblas_", "64_"), ("scipy_openblas_", ""), ("openblas_", "")):
        try:
            functions = [getattr(lib, f"{prefix}{name}{suffix}")
                         for name in ("get_corename", "get_num_threads", "set_num_threads")]
        except AttributeError:
            continue
        functions[0].restype, functions[1].restype = ctypes.c_char_p, ctypes.c_int
        functions[2].argtypes = [ctypes.c_int]
        return functions
    return None


def _openblas_state(path: str) -> tuple[str, int] | None:
    """(core name, threads) of one loaded OpenBLAS."""
    functions = _openblas_functions(path)
    return None if functions is None else (functions[0]().decode(), int(functions[1]()))


def one_thread() -> None:
    """Every loaded OpenBLAS on one thread (the one setting that can change after loading)."""
    for path in _openblas_libraries():
        functions = _openblas_functions(path)
        if functions is not None and functions[1]() != 1:
            functions[2](1)


def status() -> dict[str, str]:
    """What this process runs with: each loaded OpenBLAS's core and threads, and numpy's
    highest SIMD group in use (only what is loaded; numpy is imported)."""
    import numpy as np

    out = {}
    for path in _openblas_libraries():
        state = _openblas_state(path)
        if state is not None:
            out[os.path.basename(path)] = f"{state[0]}, {state[1]} thread{'s' if state[1] != 1 else ''}"
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__ as targets
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:           # numpy < 2
        from numpy.core._multiarray_umath import __cpu_dispatch__ as targets
        from numpy.core._multiarray_umath import __cpu_features__ as features
    out["numpy SIMD"] = "up to " + _simd_level(features, targets)
    out["numpy"] = np.__version__
    return out


def _simd_level(features: dict, targets) -> str:
    """The widest x86 SIMD group numpy's dispatch uses: of its dispatch ``targets``, the widest
    that reads True in ``features``; a switched-off target reads False, though the single
    features it groups (AVX512F, ...) still read True on a processor that has them."""
    names = [name for name in targets if name in features]
    if any(features[name] and ("AVX512" in name or name == "X86_V4") for name in names):
        return "AVX-512"
    if features.get("X86_V3", features.get("AVX2", False)):
        return "AVX2"
    return "SSE4.2" if features.get("SSE42") else "SSE2"


def departures() -> list[str]:
    """How this process's kernels differ from the pinned ones (empty when they are pinned)."""
    found = status()
    out = [f"{lib}: {state}" for lib, state in found.items()
           if "openblas" in lib.lower() and state != f"{CORE}, 1 thread"]
    if found["numpy SIMD"] != "up to AVX2":
        out.append(f"numpy's SIMD loops {found['numpy SIMD']} (pinned: up to AVX2)")
    return out


def summary() -> str:
    """One phrase for a plan's provenance: "pinned (...)" or what differs."""
    if native():
        return "native (WHOLEBODY_KERNELS=native): " + "; ".join(f"{k} {v}" for k, v in status().items())
    away = departures()
    return f"pinned (OpenBLAS {CORE}, 1 thread, numpy SIMD up to AVX2)" if not away else \
        "not pinned: " + "; ".join(away)


class KernelWarning(UserWarning):
    """This process runs with other numerical kernels than :data:`PINNED`."""


_warned = False


def check() -> None:
    """Put every loaded OpenBLAS on one thread, then warn once when this process's kernels are
    still not the pinned ones (numpy imported before wholebody, in a process started some
    other way than ``./run`` or the ``wholebody`` command)."""
    global _warned
    if _warned or native():
        return
    one_thread()
    away = departures()
    if away:
        _warned = True
        warnings.warn(KernelWarning(
            "numpy was loaded before wholebody with this processor's own numerical kernels ("
            + "; ".join(away) + "): plans can differ in their last digits, and then in their optimum, from "
            "the committed figures. For the pinned kernels, start Jupyter with `./run lab`, or restart the "
            "kernel and import wholebody before numpy (wholebody.kernels)."), stacklevel=3)


def shell_exports() -> str:
    """``export NAME=value`` lines for a shell (``./run``)."""
    if native():
        return ""
    return "\n".join(f"export {name}='{value}'" for name, value in PINNED.items())


if __name__ == "__main__":
    if sys.argv[1:] != ["--exports"]:
        sys.exit("usage: python kernels.py --exports")
    print(shell_exports())
