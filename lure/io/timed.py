"""Text tables with a time column: CATS-style files and the collignon2016 data.

CATS-style: one header line, column 0 the time in seconds, then ``x, y`` or
``x, y, angle`` per agent (the angle is dropped: lure takes headings from the path).
Delimiter: tab, comma or semicolon if the first data line has one, else whitespace.
The columns per agent come from the header names (``x1 y1 angle1 ...``, ``fish0X``,
``pos_x`` ...) or, when the header does not name them, from ``columns_per_agent=``.
Units default to metres (``units='m'|'cm'|'mm'``, or ``'px'`` with ``px_per_m=``).

collignon2016: ``# Time(s) fish0X fish0Y ...``, whitespace separated, 1 Hz, metres.
Its columns are not the same fish over time, so ``identities=False``.

The frame rate is 1 / median time step (rounded to an integer within 1 %) unless
``fps=`` is given; rows are placed at frame ``round((t - t0) * fps)``, so dropped
frames become NaN rows. Time must be finite and strictly increasing.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataError
from ..trajectory import Trajectory
from ._common import (
    check_fps,
    clean_positions,
    first_content_line,
    metres_per_unit,
    nice_fps,
    numeric_table,
    read_lines,
    row_lines,
)

_TIME = re.compile(r"#?\s*(t|time|times|timestamp|time_?s|t_?s|sec|seconds)", re.IGNORECASE)
_ANGLE = ("angle", "theta", "heading", "orientation", "ori", "phi", "yaw", "direction", "dir")
_COLLIGNON = re.compile(r"fish(\d+)([XY])")


def _strip_units(name: str) -> str:
    return re.sub(r"\(.*?\)|\[.*?\]", "", name).strip()


def is_time_name(name: str) -> bool:
    return _TIME.fullmatch(_strip_units(name)) is not None


def _kind(name: str) -> str | None:
    s = re.sub(r"[\d_\-.\s#:]", "", _strip_units(name).lower())
    if any(s.startswith(w) or s.endswith(w) for w in _ANGLE) or s == "a":
        return "a"
    for k in ("x", "y"):
        if s.startswith(k) or s.endswith(k):
            return k
    return None


def columns_from_names(names: list[str]) -> int | None:
    """2 or 3 columns per agent if the header names repeat (x, y) or (x, y, angle)."""
    kinds = [_kind(n) for n in names]
    for cpa, unit in ((2, ["x", "y"]), (3, ["x", "y", "a"])):
        if names and len(kinds) % cpa == 0 and kinds == unit * (len(kinds) // cpa):
            return cpa
    return None


def sniff_delimiter(line: str) -> str | None:
    for d in ("\t", ",", ";"):
        if d in line.rstrip():
            return d
    return None


def is_collignon_header(line: str) -> bool:
    tokens = line.split()
    if len(tokens) < 4 or tokens[0] != "#" or tokens[1].lower() != "time(s)":
        return False
    want = [f"fish{j}{a}" for j in range((len(tokens) - 2) // 2) for a in "XY"]
    return tokens[2:] == want


def _frames(path: Path, t: np.ndarray, lines_no: np.ndarray,
            fps: float | None) -> tuple[np.ndarray, float, float]:
    """Frame index of each row, the frame rate and the start time."""
    if not np.isfinite(t).all():
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise DataError(path, f"line {lines_no[k]}: time is not a finite number")
    dt = np.diff(t)
    if (dt <= 0).any():
        k = int(np.flatnonzero(dt <= 0)[0])
        raise DataError(path, f"time column not increasing at line {lines_no[k + 1]}: "
                        f"{t[k + 1]:g} s after {t[k]:g} s")
    if fps is None:
        if len(t) < 2:
            raise DataError(path, "a single data row: cannot infer the frame rate (pass fps=)")
        fps = nice_fps(dt)
    fps = check_fps(path, fps)
    frame = np.rint((t - t[0]) * fps).astype(np.int64)
    dup = np.flatnonzero(np.diff(frame) == 0)
    if len(dup):
        k = int(dup[0]) + 1
        raise DataError(path, f"line {lines_no[k]}: time {t[k]:g} s falls in the same frame as "
                        f"the previous row at {fps:g} FPS (irregular time column)")
    if frame[-1] + 1 > 2 * len(t) + 100:
        raise DataError(path, f"time column has large gaps: {len(t)} rows span "
                        f"{frame[-1] + 1} frames at {fps:g} FPS")
    return frame, fps, float(t[0])


def read_timed(path: Path, *, kind: str = "cats", fps: float | None = None,
               units: str | None = None, **opts: Any) -> Trajectory:
    """Read a CATS-style (``kind='cats'``) or collignon2016 (``kind='collignon'``) file."""
    lines = read_lines(path)
    h = first_content_line(lines)
    header = lines[h].strip()
    d0 = first_content_line(lines[h + 1:]) + h + 1
    delimiter = sniff_delimiter(lines[d0]) if d0 < len(lines) else None
    if kind == "collignon":
        if not is_collignon_header(header):
            raise DataError(path, f"line {h + 1}: expected a collignon2016 header "
                            f"'# Time(s) fish0X fish0Y ...', got {header[:60]!r}")
        names = header.split()[2:]
        delimiter = None
    else:
        body = header[1:].strip() if header.startswith("#") else header
        names = [n.strip() for n in (body.split(delimiter) if delimiter else body.split())]
        if not names or not is_time_name(names[0]):
            raise DataError(path, f"line {h + 1}: first column must be the time (a header "
                            f"like 'time x1 y1 ...'), got {header[:60]!r}")
        names = names[1:]
    cpa = columns_from_names(names)
    given = opts.get("columns_per_agent")
    if given is not None:
        if given not in (2, 3):
            raise DataError(path, f"columns_per_agent must be 2 or 3, got {given!r}")
        if cpa is not None and cpa != given:
            raise DataError(path, f"header names {cpa} columns per agent, columns_per_agent="
                            f"{given} given")
        cpa = given
    if cpa is None:
        raise DataError(path, f"line {h + 1}: cannot tell from the header whether there are 2 "
                        "(x, y) or 3 (x, y, angle) columns per agent; pass columns_per_agent=")
    if not names or len(names) % cpa:
        raise DataError(path, f"line {h + 1}: {len(names)} columns after the time is not a "
                        f"multiple of {cpa} (columns per agent)")
    n = len(names) // cpa
    a = numeric_table(path, lines, h + 1, 1 + n * cpa, delimiter)
    frame, fps, t0 = _frames(path, a[:, 0], row_lines(lines, h + 1), fps)
    u, scale = metres_per_unit(path, units, "m", opts.get("px_per_m"))
    vals = a[:, 1:].reshape(len(a), n, cpa)[..., :2] * scale
    if u == "px" and opts.get("image_height_px") is not None:
        vals[..., 1] = float(opts["image_height_px"]) * scale - vals[..., 1]
    pos = np.full((int(frame[-1]) + 1, n, 2), np.nan)
    pos[frame] = vals
    labels = [f"agent {j + 1} ({names[j * cpa]}, {names[j * cpa + 1]})" for j in range(n)]
    pos = clean_positions(path, pos, labels)
    prov: dict[str, Any] = {"source": str(path), "format": kind, "units": u,
                            "metres_per_unit": scale, "t0": t0, "columns": names}
    if len(pos) > len(a):
        prov["missing_frames"] = int(len(pos) - len(a))
    if cpa == 3:
        prov["angle_column"] = "dropped (headings come from the path)"
    return Trajectory(positions=pos, fps=fps, provenance=prov, identities=kind != "collignon")
