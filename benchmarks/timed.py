"""Time a whole command and record it for docs/benchmarks.md:

    python benchmarks/timed.py NAME [--note TEXT] -- COMMAND [ARGS...]

runs COMMAND, prints its wall time and exit status, and merges the row (by NAME) into
``benchmarks/results/commands.json`` with the machine it ran on.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import RESULTS, save, where  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     usage="timed.py NAME [--note TEXT] -- COMMAND [ARGS...]")
    parser.add_argument("name", help="the row's name")
    parser.add_argument("--note", default="", help="what to say beside the time")
    argv = sys.argv[1:]
    if "--" not in argv or argv.index("--") == len(argv) - 1:
        parser.error("give the command after --")
    split = argv.index("--")
    args, command = parser.parse_args(argv[:split]), argv[split + 1:]
    started = time.perf_counter()
    status = subprocess.call(command)
    wall = time.perf_counter() - started
    print(f"{args.name}: exit status {status}, {wall:.0f} s", file=sys.stderr)
    path = RESULTS / "commands.json"
    kept = json.loads(path.read_text())["rows"] if path.is_file() else []
    rows = [r for r in kept if r["name"] != args.name]
    rows.append({"name": args.name, "command": " ".join(command), "wall_s": round(wall, 1), "status": status,
                 "note": args.note, "machine": where()})
    save("commands", {"rows": rows})
    return status


if __name__ == "__main__":
    sys.exit(main())
