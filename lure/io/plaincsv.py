"""The project's plain CSV: long format, one row per agent per frame.

Columns (comma separated, names case-insensitive, any order): ``frame`` or ``time``
(seconds), ``id``, ``x``, ``y`` and optionally ``quality``; further columns are ignored.
``x``/``y``/``quality`` may be empty or ``nan`` for unknown; ``#`` comment lines may
precede the header (only there). An optional first line
``# lure: {json}`` (written by ``save``) carries ``fps``, ``arena``, ``roles``,
``provenance``, ``identities``, ``units``, ``n_frames`` and ``ids`` (agent order).
Without it, agents are ordered by first appearance, units are metres unless ``units=``
says otherwise, and a ``frame`` column needs ``fps=``. Rows must not go back in time.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..arena import arena_from_dict
from ..errors import DataError
from ..trajectory import Trajectory
from ._common import check_fps, clean_positions, is_number, metres_per_unit, nice_fps, read_lines

META_PREFIX = "# lure:"
_META_TYPES: dict[str, type | tuple[type, ...]] = {
    "fps": (int, float), "n_frames": int, "ids": list, "roles": list, "identities": bool,
    "units": str, "arena": dict, "provenance": dict}


def sniff(first_line: str) -> bool:
    """Is this first line a lure metadata line or a long-format header?"""
    if first_line.startswith(META_PREFIX):
        return True
    cols = {c.strip().lower() for c in first_line.split(",")}
    return {"id", "x", "y"} <= cols and bool(cols & {"frame", "time"})


def _numbers(path: Path, values: list[str], col: str, lines_no: list[int],
             empty_is_nan: bool) -> np.ndarray:
    vals = [v.strip() for v in values]
    if empty_is_nan:
        vals = [v if v else "nan" for v in vals]
    try:
        return np.loadtxt(vals, delimiter=",", comments=None, ndmin=1, dtype=float)
    except Exception:
        for v, ln in zip(vals, lines_no, strict=True):
            if not is_number(v):
                raise DataError(path, f"line {ln}, column {col!r}: {v!r} is not a number") \
                    from None
        raise DataError(path, f"column {col!r}: cannot parse numbers") from None


def _read_meta(path: Path, line: str) -> dict[str, Any]:
    try:
        meta = json.loads(line[len(META_PREFIX):])
    except json.JSONDecodeError as e:
        raise DataError(path, f"line 1: bad lure metadata JSON ({e.msg})") from None
    if not isinstance(meta, dict):
        raise DataError(path, "line 1: lure metadata must be a JSON object")
    meta = {k: v for k, v in meta.items() if v is not None or k == "arena"}  # null = absent
    for key, types in _META_TYPES.items():
        if meta.get(key) is not None and not isinstance(meta[key], types):
            raise DataError(path, f"line 1: lure metadata {key!r} has the wrong type "
                            f"({type(meta[key]).__name__})")
    return meta


def read_csv(path: Path, *, fps: float | None = None, units: str | None = None,
             **opts: Any) -> tuple[Trajectory, dict[str, Any] | None]:
    """Read a long-format CSV; returns the trajectory and the metadata (None if absent)."""
    lines = read_lines(path)
    meta = None
    idx = [i for i, s in enumerate(lines) if s.strip()]
    if lines[idx[0]].startswith(META_PREFIX):
        meta = _read_meta(path, lines[idx[0]])
        idx = idx[1:]
    while idx and lines[idx[0]].lstrip().startswith("#"):  # comments before the header
        idx = idx[1:]
    if not idx:
        raise DataError(path, "no header line")
    try:
        rows = list(csv.reader([lines[i] for i in idx]))
    except csv.Error as e:
        raise DataError(path, f"CSV syntax: {e}") from None
    header = [c.strip().lower() for c in rows[0]]
    if len(set(header)) != len(header):
        raise DataError(path, f"line {idx[0] + 1}: repeated column names {rows[0]}")
    tcol = "frame" if "frame" in header else "time"
    if not ({"id", "x", "y"} <= set(header) and tcol in header):
        raise DataError(path, f"line {idx[0] + 1}: header must name frame or time, id, x, y; "
                        f"got {rows[0]}")
    body, nums = rows[1:], [i + 1 for i in idx[1:]]
    if not body:
        raise DataError(path, "header only: no data rows")
    for r, ln in zip(body, nums, strict=True):
        if len(r) != len(header):
            raise DataError(path, f"line {ln} has {len(r)} columns, expected {len(header)}")
    col = {name: [r[k] for r in body] for k, name in enumerate(header)}
    meta = meta or {}
    ids = [s.strip() for s in col["id"]]
    if any(not s for s in ids):
        raise DataError(path, f"line {nums[ids.index('')]}: empty id")
    order = [str(s) for s in meta.get("ids", [])] or list(dict.fromkeys(ids))
    agent = {s: j for j, s in enumerate(order)}
    unknown = [s for s in ids if s not in agent]
    if unknown:
        raise DataError(path, f"id {unknown[0]!r} is not among the metadata ids {order}")
    a_idx = np.array([agent[s] for s in ids])
    t = _numbers(path, col[tcol], tcol, nums, empty_is_nan=False)
    if not np.isfinite(t).all():
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise DataError(path, f"line {nums[k]}: {tcol} is not a finite number")
    back = np.flatnonzero(np.diff(t) < 0)
    if len(back):
        raise DataError(path, f"line {nums[back[0] + 1]}: {tcol} goes back "
                        f"({t[back[0] + 1]:g} after {t[back[0]]:g}); sort rows by {tcol}")
    fps = fps if fps is not None else meta.get("fps")
    if tcol == "frame":
        if fps is None:
            raise DataError(path, "has a frame column but no fps: pass fps=")
        if (t != np.round(t)).any():
            k = int(np.flatnonzero(t != np.round(t))[0])
            raise DataError(path, f"line {nums[k]}: frame {t[k]:g} is not an integer")
        frame = (t - (0 if meta else t[0])).astype(np.int64)
    else:
        if fps is None:
            steps = np.diff(np.unique(t))
            if not len(steps):
                raise DataError(path, "all rows at one time: cannot infer fps (pass fps=)")
            fps = nice_fps(steps)
        frame = np.rint((t - (0 if meta else t[0])) * check_fps(path, fps)).astype(np.int64)
    fps = check_fps(path, fps)
    if frame[0] < 0:
        raise DataError(path, f"line {nums[0]}: negative {tcol} {t[0]:g}")
    n_frames = max(int(frame.max()) + 1, int(meta.get("n_frames", 0)))
    if n_frames > 10 * len(body) + 1000:
        raise DataError(path, f"{len(body)} rows span {n_frames} frames: frame/time jumps")
    flat = frame * len(order) + a_idx
    dup = np.flatnonzero(np.bincount(flat) > 1)
    if len(dup):
        k = int(np.flatnonzero(flat == dup[0])[1])
        raise DataError(path, f"line {nums[k]}: id {ids[k]!r} appears twice in frame "
                        f"{frame[k]}")
    u, scale = metres_per_unit(path, units if units is not None else meta.get("units"), "m",
                               opts.get("px_per_m"))
    pos = np.full((n_frames, len(order), 2), np.nan)
    pos[frame, a_idx, 0] = _numbers(path, col["x"], "x", nums, True) * scale
    pos[frame, a_idx, 1] = _numbers(path, col["y"], "y", nums, True) * scale
    pos = clean_positions(path, pos, [f"id {s!r}" for s in order])
    q = None
    if "quality" in col:
        q = np.full(pos.shape[:2], np.nan)
        q[frame, a_idx] = _numbers(path, col["quality"], "quality", nums, True)
    roles = meta.get("roles") or ()
    if roles and len(roles) != len(order):
        raise DataError(path, f"metadata lists {len(roles)} roles for {len(order)} agents")
    try:
        arena = arena_from_dict(meta["arena"]) if meta.get("arena") else None
        traj = Trajectory(positions=pos, fps=fps, arena=arena, roles=tuple(roles),
                          provenance=dict(meta.get("provenance") or {}), quality=q,
                          identities=bool(meta.get("identities", True)))
    except KeyError as e:
        raise DataError(path, f"bad lure metadata: arena lacks {e}") from None
    except (ValueError, TypeError) as e:
        raise DataError(path, f"bad lure metadata: {e}") from None
    if not meta:
        traj.provenance.update(source=str(path), format="csv", ids=order, units=u)
    return traj, (meta or None)


def _jsonable(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def save(traj: Trajectory, path: str | Path) -> Path:
    """Write ``traj`` as the project's plain CSV (metadata line + ``frame,time,id,x,y``)."""
    path = Path(path)
    t_n, n = traj.n_frames, traj.n_agents
    meta = {"lure": 1, "fps": float(traj.fps), "units": "m", "n_frames": t_n,
            "ids": [str(j) for j in range(n)], "roles": list(traj.roles),
            "identities": bool(traj.identities),
            "arena": None if traj.arena is None else traj.arena.to_dict(),
            "provenance": traj.provenance}
    line = META_PREFIX + " " + json.dumps(meta, default=_jsonable, allow_nan=True)
    frame = np.repeat(np.arange(t_n), n)
    cols = [frame, frame / traj.fps, np.tile(np.arange(n), t_n),
            traj.positions[..., 0].ravel(), traj.positions[..., 1].ravel()]
    names, fmt = "frame,time,id,x,y", ["%d", "%.10g", "%d", "%.17g", "%.17g"]
    if traj.quality is not None:
        cols.append(np.asarray(traj.quality, dtype=float).ravel())
        names, fmt = names + ",quality", [*fmt, "%.17g"]
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(line + "\n" + names + "\n")
        np.savetxt(fh, np.column_stack(cols), fmt=fmt, delimiter=",")
    return path
