"""``load`` / ``load_trials``: format detection, folders of trials, arenas and gaps."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..arena import Arena, arena_from_dict, fit_arena, fit_square
from ..errors import DataError
from ..trajectory import ROBOT, Trajectory
from . import idtracker, plaincsv, timed
from ._common import KNOWN_OPTS, first_content_line, natural_key, read_lines, trial_name
from .idtrackerai import read_npy

FORMATS = ("idtracker", "cats", "collignon", "idtrackerai", "csv")
# preferred idTracker file of a trial folder, best first
TRIAL_FILES = ("trajectories_nogaps.txt", "trajectories.txt", "trajectories_nogaps.mat",
               "trajectories.mat")
DATA_SUFFIXES = {".txt", ".csv", ".tsv", ".dat", ".mat", ".npy"}
NOT_DATA = ("robot_index", "readme", "license", "licence", "notes")
SNIFF_BYTES = 1 << 16
TRIAL_DIR = re.compile(r"\d+_.+")  # papaspyros2019 trial folder, '<k>_<group>'


def detect_format(path: str | Path) -> str:
    """Format name of a file, from its extension and its first line (never unpickles).

    ``.mat`` -> idtracker, ``.npy`` -> idtrackerai; text: a ``# lure:`` line or a
    ``frame|time,id,x,y`` header -> csv; ``X1 Y1 ProbId1 ...`` (or a headerless
    ``trajectories*.txt`` of 3 tab-separated columns per agent) -> idtracker;
    ``# Time(s) fish0X fish0Y ...`` -> collignon; a first column named time -> cats.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".mat":
        return "idtracker"
    if suffix == ".npy":
        return "idtrackerai"
    if suffix == ".npz":
        raise DataError(p, "unknown format: .npz archives (e.g. TRex) are not supported")
    lines = read_lines(p, limit=SNIFF_BYTES)
    first = lines[first_content_line(lines)].rstrip()
    if plaincsv.sniff(first):
        return "csv"
    if idtracker.sniff(first, p.name):
        return "idtracker"
    if timed.is_collignon_header(first):
        return "collignon"
    body = first[1:].strip() if first.startswith("#") else first
    d = timed.sniff_delimiter(body)
    names = body.split(d) if d else body.split()
    if names and timed.is_time_name(names[0]) and len(names) > 1:
        return "cats"
    raise DataError(p, f"unknown format (first line {first[:60]!r}); pass format= one of "
                    f"{', '.join(FORMATS)}")


def _read(path: Path, fmt: str, fps: float | None, units: str | None,
          allow_pickle: bool, opts: dict[str, Any]) -> tuple[Trajectory, dict | None]:
    """One file -> (trajectory without arena or gap filling, lure CSV metadata or None)."""
    if fmt == "idtracker":
        reader = idtracker.read_mat if path.suffix.lower() == ".mat" else idtracker.read_txt
        traj = reader(path, fps=fps, units=units, **opts)
        robot_file = path.parent / "robot_index.txt"
        if robot_file.is_file():
            robots = idtracker.read_robot_index(robot_file, traj.n_agents)
            roles = tuple(ROBOT if j in robots else r for j, r in enumerate(traj.roles))
            traj = replace(traj, roles=roles,
                           provenance={**traj.provenance, "robot_index": robots})
        return traj, None
    if fmt in ("cats", "collignon"):
        return timed.read_timed(path, kind=fmt, fps=fps, units=units, **opts), None
    if fmt == "idtrackerai":
        return read_npy(path, fps=fps, units=units, allow_pickle=allow_pickle, **opts), None
    if fmt == "csv":
        return plaincsv.read_csv(path, fps=fps, units=units, **opts)
    raise DataError(path, f"unknown format {fmt!r}; expected one of {', '.join(FORMATS)}")


def _trial_file(folder: Path) -> Path | None:
    for name in TRIAL_FILES:
        if (folder / name).is_file():
            return folder / name
    return None


def _folder_files(folder: Path, fmt: str) -> list[tuple[Path, str, str]]:
    """(file, format, name) of every trial below ``folder``, sorted naturally."""
    own = _trial_file(folder)
    if own is not None and fmt in ("auto", "idtracker"):
        return [(own, "idtracker", trial_name(folder))]
    subdirs = sorted((d for d in folder.iterdir() if d.is_dir() and not d.name.startswith(".")),
                     key=lambda d: natural_key(d.name))
    trials = [(d, f) for d in subdirs if (f := _trial_file(d)) is not None]
    if trials and fmt in ("auto", "idtracker"):
        return [(f, "idtracker", trial_name(d)) for d, f in trials]
    files = sorted((f for f in folder.iterdir() if f.is_file() and not f.name.startswith(".")
                    and f.suffix.lower() in DATA_SUFFIXES
                    and not f.stem.lower().startswith(NOT_DATA)),
                   key=lambda f: natural_key(f.name))
    if not files:
        raise DataError(folder, "no trajectory files found (neither <k>_<group>/trajectories"
                        "*.txt trial folders nor data files)")
    found = [(f, detect_format(f) if fmt == "auto" else fmt, f"{folder.name}/{f.stem}")
             for f in files]
    kinds = sorted({k for _, k, _ in found})
    if len(kinds) > 1:
        raise DataError(folder, f"files of several formats ({', '.join(kinds)}); load them "
                        "one by one or pass format=")
    return found


def _set_arena(trajs: list[Trajectory], done: list[bool], arena: Any,
               fitter: Callable[[np.ndarray], Arena], where: Path) -> list[Trajectory]:
    if arena is None:
        return [replace(t, arena=None) for t in trajs]
    if isinstance(arena, dict):
        arena = arena_from_dict(arena)
    if not isinstance(arena, str):
        if not hasattr(arena, "wall_distance"):
            raise TypeError(f"arena must be 'auto', None, a dict or an Arena, got {arena!r}")
        return [replace(t, arena=arena) for t in trajs]
    if arena != "auto":
        raise TypeError(f"arena must be 'auto', None, a dict or an Arena, got {arena!r}")
    todo = [t for t, d in zip(trajs, done, strict=True) if not d]
    if not todo:
        return trajs
    pts = np.concatenate([t.positions.reshape(-1, 2) for t in todo])
    try:
        fitted = fitter(pts)
    except ValueError as e:
        raise DataError(where, f"cannot fit an arena ({e}); pass arena=None or an Arena") \
            from None
    return [t if d else replace(t, arena=fitted) for t, d in zip(trajs, done, strict=True)]


def _load(path: str | Path, format: str, fps: float | None, units: str | None, arena: Any,
          max_gap: int, allow_pickle: bool, opts: dict[str, Any]
          ) -> tuple[list[Trajectory], bool]:
    p = Path(path)
    unknown = set(opts) - KNOWN_OPTS
    if unknown:
        raise TypeError(f"unknown option(s) {sorted(unknown)}; known: {sorted(KNOWN_OPTS)}")
    if format != "auto" and format not in FORMATS:
        raise DataError(p, f"unknown format {format!r}; expected 'auto' or one of "
                        f"{', '.join(FORMATS)}")
    if not p.exists():
        raise DataError(p, "no such file or folder")
    if p.is_dir():
        files = _folder_files(p, format)
        pickle_ok, single = False, len(files) == 1 and _trial_file(p) is not None
    else:
        fmt = detect_format(p) if format == "auto" else format
        name = trial_name(p.parent) if TRIAL_DIR.fullmatch(p.parent.name) else p.stem
        files, pickle_ok, single = [(p, fmt, name)], allow_pickle, True
    trajs, done = [], []
    for f, fmt, name in files:
        traj, meta = _read(f, fmt, fps, units, pickle_ok, dict(opts))
        if meta is None:  # a lure CSV keeps exactly the provenance it was saved with
            for key, val in (("source", str(f)), ("format", fmt), ("name", name)):
                traj.provenance.setdefault(key, val)
            traj = traj.fill_gaps(int(max_gap))
        trajs.append(traj)
        done.append(meta is not None and "arena" in meta)
    fitter = fit_square if files[0][1] == "collignon" else fit_arena
    return _set_arena(trajs, done, arena, fitter, p), single


def load(path: str | Path, format: str = "auto", *, fps: float | None = None,
         units: str | None = None, arena: Any = "auto", max_gap: int = 7,
         allow_pickle: bool = False, **opts: Any) -> Trajectory | list[Trajectory]:
    """Load a file (-> Trajectory) or a folder of trials (-> list, natural trial order).

    ``arena='auto'`` fits one arena to all loaded positions pooled (``fit_square`` for
    collignon2016, else ``fit_arena``); a lure CSV keeps the arena it was saved with.
    An Arena (or its ``to_dict``) is used as is; None leaves it unset. NaN runs of at
    most ``max_gap`` frames are interpolated (not in lure CSVs, already processed).
    ``opts``: ``px_per_m``, ``image_height_px``, ``flip_y``, ``columns_per_agent``.

    Folders: ``<k>_<group>/trajectories_nogaps.txt`` trial folders (else
    ``trajectories.txt``, else ``.mat``), with ``robot_index.txt`` (0-based) marking the
    robot; or a flat folder of files of one format (README/robot_index files ignored). A
    trial folder (holding ``trajectories*.txt|.mat`` itself) gives one Trajectory.
    Pickled ``.npy`` files are unpickled only when named directly with
    ``allow_pickle=True``; a folder scan never unpickles.
    """
    trajs, single = _load(path, format, fps, units, arena, max_gap, allow_pickle, opts)
    return trajs[0] if single else trajs


def load_trials(path: str | Path, format: str = "auto", **kwargs: Any) -> list[Trajectory]:
    """Like ``load`` but always a list; ``path='default'`` uses ``lure.datasets.default()``."""
    if isinstance(path, str) and path == "default":
        try:
            from .. import datasets
        except ImportError as e:
            raise ImportError("load_trials('default') needs lure.datasets, which is not "
                              f"available ({e}); pass a file or folder instead") from e
        got = datasets.default()
        if isinstance(got, Trajectory):
            return [got]
        if isinstance(got, list | tuple):
            return list(got)
        path = got
    out = load(path, format, **kwargs)
    return out if isinstance(out, list) else [out]
