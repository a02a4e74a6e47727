"""Built-in data sets: ``default()``, synthetic zebrafish from the calibrated fish model.

``default()`` is 10 trials of 5 fish, 30 min at 15 FPS (27,000 frames), in the paper's
1 m square tank, simulated by ``lure.fishmodel`` with the calibrated parameters
(``data/fish_params.json``). The first call generates them (well under a minute) and
caches them as a compressed ``.npz`` under ``<data home>/fishmodel/``, where the data
home is ``lure.fetch.data_home()`` (``$LURE_DATA``, else ``~/.cache/lure``). The cache
file name holds a hash of the parameters, seed, shape and model version, so changing
any of them regenerates; files are written atomically. Positions are stored (and always
returned) rounded to float32, so a cached and a fresh result are identical.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .arena import SquareArena
from .atomic import write_atomic
from .fishmodel import MODEL_VERSION, FishParams, calibrated, simulate
from .trajectory import Trajectory

DEFAULT_TRIALS = 10
DEFAULT_FISH = 5
DEFAULT_MINUTES = 30.0
DEFAULT_SEED = 0
FPS = 15.0


def data_home() -> Path:
    """``lure.fetch.data_home()`` when available, else the same rule here."""
    try:
        from .fetch import data_home as fetch_home
    except ImportError:
        env = os.environ.get("LURE_DATA")
        return Path(env).expanduser() if env else Path.home() / ".cache" / "lure"
    return fetch_home()


def cache_key(spec: dict[str, Any]) -> str:
    """Short hash of a generation spec (parameters, seed, sizes, model version)."""
    blob = json.dumps(spec, sort_keys=True, separators=(",", ":")).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def _read_npz(path: Path, shape: tuple[int, ...], key: str) -> np.ndarray | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            pos, meta = z["positions"], json.loads(str(z["meta"]))
    except (OSError, ValueError, KeyError):
        return None  # missing or corrupt: regenerate
    if pos.shape != shape or meta.get("key") != key:
        return None
    return pos


def synthetic(n_trials: int = DEFAULT_TRIALS, n_fish: int = DEFAULT_FISH,
              minutes: float = DEFAULT_MINUTES, seed: int = DEFAULT_SEED,
              params: FishParams | None = None, arena: SquareArena | None = None,
              cache: bool = True, name: str = "synthetic") -> list[Trajectory]:
    """Cached synthetic trials of the fish model (see the module docstring)."""
    params = params or calibrated()
    arena = arena or SquareArena(1.0)
    n_frames = int(round(minutes * 60 * FPS))
    spec = {"params": params.to_dict(), "seed": int(seed), "n_trials": int(n_trials),
            "n_fish": int(n_fish), "n_frames": n_frames, "fps": FPS, "arena": arena.to_dict(),
            "model_version": MODEL_VERSION}
    key = cache_key(spec)
    path = data_home() / "fishmodel" / f"{name}_{key}.npz"
    shape = (n_trials, n_frames, n_fish, 2)
    pos = _read_npz(path, shape, key) if cache else None
    if pos is None:
        trials = simulate(arena, n_fish, n_frames, seed, params, n_trials, fps=FPS)
        pos = np.stack([t.positions for t in trials]).astype(np.float32)
        if cache:
            meta = np.array(json.dumps({**spec, "key": key}))
            write_atomic(path, lambda f: np.savez_compressed(f, positions=pos, meta=meta))
    prov = {"source": f"lure.datasets.{name}", "seed": int(seed),
            "model_version": MODEL_VERSION, "params": params.to_dict(), "cache_key": key}
    return [Trajectory(pos[k].astype(np.float64), FPS, arena,
                       provenance={**prov, "name": f"{name}/{k + 1:02d}", "replica": k})
            for k in range(n_trials)]


def default(seed: int = DEFAULT_SEED) -> list[Trajectory]:
    """10 synthetic 30-minute trials of 5 fish in the 1 m square tank at 15 FPS."""
    return synthetic(DEFAULT_TRIALS, DEFAULT_FISH, DEFAULT_MINUTES, seed, name="default")
