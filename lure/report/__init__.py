"""Figures of evolution runs, as in the paper: scores, distributions, traces, curves.

``make_report(run_dirs, out, data)`` writes ``scores``, ``distributions``, ``traces``
and ``evolution`` as PNG and PDF; ``lure.report.runs`` finds, loads and re-simulates
run directories.
"""

from .build import FIGURES, Report, make_report
from .runs import CONTROL, Run, find_runs, group_by_case, load_run, load_runs

__all__ = ["CONTROL", "FIGURES", "Report", "Run", "find_runs", "group_by_case", "load_run",
           "load_runs", "make_report"]
