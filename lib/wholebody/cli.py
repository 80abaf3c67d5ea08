"""The ``wholebody`` command line.

    wholebody figures [--only NAME] [--list] [--out DIR] [--save-notebooks]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import paths
from .errors import WholeBodyError


def _figures(args) -> int:
    from . import figures

    if args.list:
        for nb in figures.NOTEBOOKS:
            print(f"{nb.name:10s} notebooks/{nb.notebook}: {nb.about}")
            for out in nb.outputs:
                print(f"{'':10s}   {out}")
        return 0
    selected = figures.select(args.only)
    out = Path(args.out).resolve() if args.out else paths.figures_dir()
    out.mkdir(parents=True, exist_ok=True)
    for i, nb in enumerate(selected, 1):
        print(f"[{i}/{len(selected)}] running notebooks/{nb.notebook} ...", flush=True)
        started = time.time()
        seconds = figures.run_notebook(nb, out, save_notebook=args.save_notebooks)
        for name in nb.outputs:
            path = out / name
            if not path.is_file() or path.stat().st_mtime < started:
                print(f"error: notebooks/{nb.notebook} did not write {path}", file=sys.stderr)
                return 1
            print(f"      wrote {path} ({path.stat().st_size / 1024:.0f} KB)")
        print(f"      done in {seconds:.1f} s", flush=True)
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="wholebody", description="Whole-body motion planning "
                                     "with centroidal dynamics and full kinematics.")
    sub = parser.add_subparsers(dest="command", required=True)
    fig = sub.add_parser("figures", help="regenerate the figures by executing their notebooks")
    fig.add_argument("--only", metavar="NAME", help="one notebook (see --list) or one output file")
    fig.add_argument("--list", action="store_true", help="list the notebooks and the files they write")
    fig.add_argument("--out", metavar="DIR", help="write the figures here instead of figures/")
    fig.add_argument("--save-notebooks", action="store_true",
                     help="store the executed notebooks, with outputs, back into notebooks/")
    fig.set_defaults(run=_figures)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except WholeBodyError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
