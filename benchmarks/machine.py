"""Where the benchmarks keep their results; each row names its machine
(:func:`wholebody.provenance.where`)."""

from __future__ import annotations

import json
from pathlib import Path

from wholebody.provenance import where  # noqa: F401  (re-exported for the benchmarks)

RESULTS = Path(__file__).resolve().parent / "results"


def save(name: str, data: dict) -> Path:
    """Write ``data`` as ``benchmarks/results/NAME.json``."""
    RESULTS.mkdir(exist_ok=True)
    path = RESULTS / f"{name}.json"
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    return path
