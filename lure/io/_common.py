"""Shared helpers for the readers: strict text parsing, units, names, checks."""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..errors import DataError

# metres per unit; "px" needs a calibration (px_per_m)
UNIT_SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001}
KNOWN_OPTS = frozenset({"px_per_m", "image_height_px", "flip_y", "columns_per_agent"})
_NUMBER = re.compile(r"\s*[+-]?(nan|inf|infinity|(\d+\.?\d*|\.\d+)(e[+-]?\d+)?)\s*",
                     re.IGNORECASE | re.ASCII)
_DIGITS = re.compile(r"(\d+)")


def natural_key(name: str) -> list[tuple[int, int | str]]:
    """Sort key putting 'trial2' before 'trial10'."""
    return [(0, int(p)) if p.isdigit() else (1, p.lower()) for p in _DIGITS.split(name) if p]


def trial_name(folder: Path) -> str:
    """'1_fish_only' -> 'fish_only/1'; any other folder name is kept as is."""
    m = re.fullmatch(r"(\d+)_(.+)", folder.name)
    return f"{m[2]}/{int(m[1])}" if m else folder.name


def is_number(token: str) -> bool:
    return _NUMBER.fullmatch(token) is not None


def read_lines(path: Path, limit: int | None = None) -> list[str]:
    """The file's lines (``\\n``, ``\\r\\n`` or ``\\r``); DataError if not non-empty text."""
    try:
        with open(path, "rb") as fh:
            data = fh.read() if limit is None else fh.read(limit)
    except OSError as e:
        raise DataError(path, f"cannot read: {e.strerror or e}") from None
    if not data.strip():
        raise DataError(path, "empty file")
    if b"\x00" in data:
        raise DataError(path, "binary data (NUL bytes): not a text file")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        if limit is not None and e.start >= len(data) - 4:  # cut inside a character
            text = data[: e.start].decode("utf-8-sig", errors="replace")
        else:
            raise DataError(path, f"not UTF-8 text (undecodable byte at offset {e.start})") \
                from None
    if not text.strip():
        raise DataError(path, "empty file (whitespace only)")
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def first_content_line(lines: Sequence[str], skip_comments: bool = False) -> int:
    """Index of the first non-blank (and, optionally, non-'#') line."""
    for i, line in enumerate(lines):
        s = line.strip()
        if s and not (skip_comments and s.startswith("#")):
            return i
    return len(lines)


def split_fields(line: str, delimiter: str | None) -> list[str]:
    return line.split() if delimiter is None else line.rstrip().split(delimiter)


def numeric_table(path: Path, lines: Sequence[str], start: int, ncols: int,
                  delimiter: str | None, what: str = "columns") -> np.ndarray:
    """Parse ``lines[start:]`` (blank lines skipped) into a ``(rows, ncols)`` float array.

    Trailing whitespace (e.g. idTracker's trailing tab) is ignored. Any other deviation —
    a different number of fields, a token that is not a number, an infinite value — is
    a DataError naming the 1-based line and column.
    """
    fast = _fast_table(lines, start, ncols, delimiter)
    if fast is not None:
        return fast
    idx = [i for i in range(start, len(lines)) if lines[i].strip()]
    if not idx:
        raise DataError(path, "header only: no data rows")
    rows = [lines[i].rstrip() for i in idx]
    if delimiter is None:
        counts = [len(r.split()) for r in rows]
    else:
        counts = [r.count(delimiter) + 1 for r in rows]
    for k, c in enumerate(counts):
        if c != ncols:
            raise DataError(path, f"line {idx[k] + 1} has {c} {what}, expected {ncols}")
    try:
        a = np.loadtxt(rows, delimiter=delimiter, comments=None, ndmin=2, dtype=float)
    except Exception as err:  # numpy's message names neither the file nor the real line
        for k, r in enumerate(rows):
            for c, tok in enumerate(split_fields(r, delimiter)):
                if not is_number(tok):
                    raise DataError(path, f"line {idx[k] + 1}, column {c + 1}: {tok.strip()!r}"
                                    " is not a number") from None
        raise DataError(path, f"cannot parse numbers: {err}") from None
    if a.shape != (len(rows), ncols):
        raise DataError(path, f"expected {ncols} {what} per line, parsed {a.shape}")
    bad = np.isinf(a)
    if bad.any():
        k, c = np.argwhere(bad)[0]
        raise DataError(path, f"line {idx[k] + 1}, column {c + 1}: infinite value")
    return a


def _fast_table(lines: Sequence[str], start: int, ncols: int,
                delimiter: str | None) -> np.ndarray | None:
    """The common, well-formed case in one numpy call; None means "check line by line"."""
    block = "\n".join(lines[start:])
    if not block.strip():
        return None
    try:
        a = np.loadtxt(io.StringIO(block), delimiter=delimiter, comments=None, ndmin=2,
                       dtype=float)
    except Exception:
        return None
    if a.shape[0] == 0 or a.shape[1] != ncols or np.isinf(a).any():
        return None
    return a


def row_lines(lines: Sequence[str], start: int) -> np.ndarray:
    """1-based line numbers of the data rows ``numeric_table`` parsed (for messages)."""
    return np.array([i + 1 for i in range(start, len(lines)) if lines[i].strip()])


def metres_per_unit(path: Path, units: str | None, default: str,
                    px_per_m: float | None = None) -> tuple[str, float]:
    """(units, metres per unit); 'px' needs ``px_per_m``; unknown units are a DataError."""
    u = default if units is None else str(units).strip().lower()
    if u in UNIT_SCALE:
        return u, UNIT_SCALE[u]
    if u in ("px", "pixel", "pixels"):
        if px_per_m is None:
            raise DataError(path, "positions are in pixels and the units are unknown: pass "
                            "px_per_m= (pixels per metre) or units='m'/'cm'/'mm'")
        ppm = float(px_per_m)
        if not (np.isfinite(ppm) and ppm > 0):
            raise DataError(path, f"px_per_m must be positive, got {px_per_m!r}")
        return "px", 1.0 / ppm
    raise DataError(path, f"unknown units {units!r} (expected 'm', 'cm', 'mm' or 'px')")


def nice_fps(dt: np.ndarray) -> float:
    """Frame rate from time steps: 1/median, rounded to an integer when within 1 %."""
    fps = 1.0 / float(np.median(dt))
    r = round(fps)
    return float(r) if r >= 1 and abs(fps - r) <= 0.01 * fps else fps


def check_fps(path: Path, fps: float) -> float:
    try:
        f = float(fps)
    except (TypeError, ValueError):
        raise DataError(path, f"fps must be a number, got {fps!r}") from None
    if not (np.isfinite(f) and f > 0):
        raise DataError(path, f"fps must be positive, got {fps!r}")
    return f


def clean_positions(path: Path, pos: np.ndarray, labels: Sequence[str]) -> np.ndarray:
    """NaN both coordinates where one is NaN; DataError for an agent never seen."""
    pos = np.array(pos, dtype=float)
    if pos.ndim != 3 or pos.shape[-1] != 2 or pos.shape[0] == 0 or pos.shape[1] == 0:
        raise DataError(path, f"no positions (array shape {pos.shape})")
    if np.isinf(pos).any():
        raise DataError(path, "infinite positions")
    missing = ~np.isfinite(pos).all(axis=-1)
    pos[missing] = np.nan
    never = np.flatnonzero(missing.all(axis=0))
    if len(never):
        names = ", ".join(labels[j] if j < len(labels) else f"agent {j + 1}" for j in never)
        raise DataError(path, f"{names}: no finite position in any frame (all NaN)")
    return pos
