"""idTracker output: ``trajectories*.txt`` (tab-separated ``Xi Yi ProbIdi``) and ``.mat``.

Values are pixels with the image y axis pointing down. The default calibration is the
papaspyros2019 rig: 1.11 m per 1024 px, y flipped about a 1024 px high image, i.e.
``x_m = x_px / px_per_m`` and ``y_m = (image_height_px - y_px) / px_per_m``. There is no
time column; the frame rate defaults to 15 FPS. ``ProbId`` is kept as ``quality``.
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
    is_number,
    metres_per_unit,
    numeric_table,
    read_lines,
)

RIG_SIZE_M = 1.11  # papaspyros2019: 1.11 m per 1024 px
RIG_IMAGE_PX = 1024
DEFAULT_PX_PER_M = RIG_IMAGE_PX / RIG_SIZE_M
DEFAULT_FPS = 15.0
_HEADER_TOKEN = re.compile(r"(X|Y|ProbId)(\d+)")


def is_header(tokens: list[str]) -> bool:
    """True for an idTracker header line split into tokens (``X1 Y1 ProbId1 ...``)."""
    return bool(tokens) and all(_HEADER_TOKEN.fullmatch(t) for t in tokens)


def sniff(first_line: str, name: str) -> bool:
    """Does a text file with this first line (and file name) look like idTracker output?"""
    tokens = first_line.split()
    if is_header(tokens):
        return True
    # some idTracker files (e.g. papaspyros2019 Follower_model/2) have no header at all
    return (name.lower().startswith("trajectories") and "\t" in first_line
            and len(tokens) % 3 == 0 and all(is_number(t) for t in tokens))


def calibrate(path: Path, px: np.ndarray, units: str | None,
              opts: dict[str, Any]) -> tuple[np.ndarray, dict[str, Any]]:
    """Pixel positions ``(..., 2)`` -> metres, and the calibration used (for provenance)."""
    u, scale = metres_per_unit(path, units, "px", opts.get("px_per_m", DEFAULT_PX_PER_M))
    out = np.array(px, dtype=float) * scale
    cal: dict[str, Any] = {"units": u, "metres_per_unit": scale}
    if u == "px":
        height = float(opts.get("image_height_px", RIG_IMAGE_PX))
        flip = bool(opts.get("flip_y", True))
        if flip:
            out[..., 1] = (height - px[..., 1]) * scale
        cal.update(px_per_m=1.0 / scale, image_height_px=height, flip_y=flip)
    return out, cal


def _finish(path: Path, px: np.ndarray, quality: np.ndarray | None, fps: float | None,
            units: str | None, opts: dict[str, Any], fmt: str) -> Trajectory:
    n = px.shape[1]
    pos, cal = calibrate(path, px, units, opts)
    pos = clean_positions(path, pos, [f"agent {j + 1} (X{j + 1}, Y{j + 1})" for j in range(n)])
    fps = check_fps(path, DEFAULT_FPS if fps is None else fps)
    prov = {"source": str(path), "format": "idtracker", "file_type": fmt, "calibration": cal}
    return Trajectory(positions=pos, fps=fps, provenance=prov, quality=quality)


def read_txt(path: Path, *, fps: float | None = None, units: str | None = None,
             **opts: Any) -> Trajectory:
    """Read an idTracker ``trajectories*.txt`` file (with or without its header line)."""
    lines = read_lines(path)
    i = first_content_line(lines)
    first = lines[i].rstrip()
    delimiter = "\t" if "\t" in first else None
    tokens = first.split(delimiter) if delimiter else first.split()
    if is_header(tokens):
        n = -(-len(tokens) // 3)
        expected = [f"{k}{j + 1}" for j in range(n) for k in ("X", "Y", "ProbId")]
        if tokens != expected:
            k = next(k for k in range(len(expected))
                     if k >= len(tokens) or tokens[k] != expected[k])
            got = tokens[k] if k < len(tokens) else "(end of line)"
            raise DataError(path, f"line {i + 1}: header column {k + 1} is {got!r}, expected "
                            f"{expected[k]!r} (idTracker header 'X1 Y1 ProbId1 X2 ...')")
        start = i + 1
        j = start + first_content_line(lines[start:])
        delimiter = "\t" if j >= len(lines) or "\t" in lines[j].rstrip() else None
    elif all(is_number(t) for t in tokens):
        if len(tokens) % 3:
            raise DataError(path, f"line {i + 1} has {len(tokens)} columns; idTracker files "
                            "have 3 per individual (X, Y, ProbId)")
        n, start = len(tokens) // 3, i
    else:
        raise DataError(path, f"line {i + 1} is not an idTracker header "
                        f"('X1<TAB>Y1<TAB>ProbId1 ...'): {first[:60]!r}")
    a = numeric_table(path, lines, start, 3 * n, delimiter)
    a = a.reshape(len(a), n, 3)
    return _finish(path, a[..., :2], a[..., 2], fps, units, opts, "txt")


def read_mat(path: Path, *, fps: float | None = None, units: str | None = None,
             **opts: Any) -> Trajectory:
    """Read an idTracker ``.mat`` file (keys ``trajectories`` (T,N,2), ``probtrajectories``)."""
    import scipy.io

    try:
        m = scipy.io.loadmat(str(path))
    except Exception as e:  # scipy raises many types for a broken file
        raise DataError(path, f"cannot read as a MATLAB file: {e}") from None
    if "trajectories" not in m:
        keys = sorted(k for k in m if not k.startswith("__"))
        raise DataError(path, f"no 'trajectories' variable (found {keys})")
    px = np.asarray(m["trajectories"])
    if px.dtype.kind not in "fiu" or px.ndim != 3 or px.shape[-1] != 2:
        raise DataError(path, f"'trajectories' must be a numeric (T, N, 2) array, got "
                        f"{px.dtype} {px.shape}")
    q = m.get("probtrajectories")
    if q is not None:
        q = np.asarray(q)
        if q.dtype.kind not in "fiu" or q.shape != px.shape[:2]:
            raise DataError(path, f"'probtrajectories' ({q.dtype} {q.shape}) does not match "
                            f"'trajectories' {px.shape[:2]}")
        q = q.astype(float)
    return _finish(path, px.astype(float), q, fps, units, opts, "mat")


def read_robot_index(path: Path, n_agents: int) -> list[int]:
    """0-based robot columns listed in a ``robot_index.txt`` file."""
    lines = read_lines(path)
    tokens = " ".join(lines).replace(",", " ").split()
    out = []
    for t in tokens:
        if not re.fullmatch(r"\d+", t):
            raise DataError(path, f"{t!r} is not a 0-based agent index")
        k = int(t)
        if k >= n_agents:
            raise DataError(path, f"robot index {k} out of range for {n_agents} agents "
                            f"(0-based, expected 0..{n_agents - 1})")
        out.append(k)
    return sorted(set(out))
