#!/usr/bin/env python
"""Figures of evolution runs, as in the paper (Figs. 2-4) plus evolution curves.

    python scripts/report.py RUN_DIR... [--out renders/figures] [--data PATH]

RUN_DIR is a run directory or a folder searched recursively for run directories
(those holding result.json). Writes scores, distributions, traces and evolution as
PNG and PDF into --out and prints the paths written.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

from lure.report import make_report


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="run directories or folders of them")
    ap.add_argument("--out", type=Path, default=Path("renders/figures"),
                    help="output folder (default renders/figures)")
    ap.add_argument("--data", default=None,
                    help="trials for the Control and the re-simulations (default: each "
                         "run's configured data)")
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            report = make_report(args.runs, args.out, args.data)
        except (FileNotFoundError, ValueError) as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    c = report.control
    print(f"Control: {len(c)} trials, S = "
          + ", ".join(f"{s['S']:.3f}" for s in c))
    for case, runs in report.runs.items():
        s = [r.scores["S"] for r in runs]
        print(f"{case}: {len(runs)} run(s), best S = " + ", ".join(f"{x:.3f}" for x in s))
    for p in report.files:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
