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


def merge(name: str, rows: list[dict], key, order=None, extra: dict | None = None) -> Path:
    """Write ``rows`` into ``benchmarks/results/NAME.json`` in place of the saved rows with the
    same ``key(row)``, keeping the others, sorted by ``order(row)`` when given; ``extra``: the
    file's other entries."""
    path = RESULTS / f"{name}.json"
    kept = json.loads(path.read_text())["rows"] if path.is_file() else []
    done = {key(r) for r in rows}
    merged = [r for r in kept if key(r) not in done] + list(rows)
    if order is not None:
        merged.sort(key=order)
    return save(name, {**(extra or {}), "rows": merged})
