#!/usr/bin/env python
"""Score fish groups and robot trials with the paper's biomimetic score.

    python scripts/score.py DATA [--candidates DATA] [--json]

DATA is a trial file or folder (any format ``lure.load`` reads, or ``default``). The
Control scores each DATA trial against the pooled other trials (leave one out). With
``--candidates``, each candidate trial is scored against all of DATA's fish pooled: on
its robot (focal agent) when it holds one, else as a whole group.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from lure.features import FEATURE_NAMES, FEATURES
from lure.io import load_trials
from lure.score import Scorer, summarise


def _table(rows: dict[str, dict[str, dict[str, float]]]) -> str:
    names = list(rows)
    head = f"{'feature':<28}" + "".join(f"{n:>22}" for n in names)
    lines = [head, "-" * len(head)]
    for k in [*FEATURES, "S"]:
        label = f"{k}  {FEATURE_NAMES.get(k, 'biomimetic score')}"
        cells = "".join(f"{rows[n][k]['mean']:>13.3f} ± {rows[n][k]['sd']:<6.3f}" for n in names)
        lines.append(f"{label:<28}{cells}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", help="reference fish-only trials (file, folder or 'default')")
    ap.add_argument("--candidates", help="trials to score against DATA's pooled fish")
    ap.add_argument("--bins", type=int, default=None, help="bins per feature (default 30)")
    ap.add_argument("--max-gap", type=int, default=7,
                    help="interpolate NaN runs up to this many frames (default 7)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    reference = load_trials(args.data, max_gap=args.max_gap)
    bins = None
    if args.bins is not None:
        from lure.score import default_bins
        bins = default_bins(reference[0].arena, args.bins)
    scorer = Scorer(reference, bins)
    control = scorer.control()
    cand_scores = None
    if args.candidates:
        cands = load_trials(args.candidates, max_gap=args.max_gap)
        cand_scores = [scorer.score(t) for t in cands]
    elapsed = time.perf_counter() - t0

    summary = {"control": summarise(control)}
    if cand_scores is not None:
        summary["candidates"] = summarise(cand_scores)
    if args.json:
        means = {name: {k: v["mean"] for k, v in s.items()} for name, s in summary.items()}
        print(json.dumps({"control": means["control"], "candidates": means.get("candidates")}))
        return 0
    print(f"reference: {args.data} ({len(reference)} trials)")
    if args.candidates:
        print(f"candidates: {args.candidates} ({len(cand_scores)} trials)")
    print(_table(summary))
    print(f"({elapsed:.1f} s, {scorer.bins.n_bins} bins per feature)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
