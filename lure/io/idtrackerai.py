"""idtracker.ai ``trajectories.npy``.

The file is normally a *pickled* dict (``trajectories`` (T, N, 2) px,
``frames_per_second``, ``body_length``, ``id_probabilities``). Unpickling can run
arbitrary code, so it happens only when the caller names the file directly **and**
passes ``allow_pickle=True``; folder scans never unpickle. A plain numeric ``(T, N, 2)``
``.npy`` array needs no pickle and always loads. Positions are pixels: pass
``px_per_m=`` (and ``image_height_px=`` to flip the image y axis up), or ``units=``
'm'/'cm'/'mm' if the file is already calibrated.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import DataError
from ..trajectory import Trajectory
from ._common import check_fps, clean_positions, metres_per_unit

NPY_MAGIC = b"\x93NUMPY"


def _load_npy(path: Path, allow_pickle: bool) -> Any:
    try:
        with open(path, "rb") as fh:
            magic = fh.read(len(NPY_MAGIC))
    except OSError as e:
        raise DataError(path, f"cannot read: {e.strerror or e}") from None
    if not magic:
        raise DataError(path, "empty file")
    if magic != NPY_MAGIC:
        raise DataError(path, "not a NumPy .npy file (bad magic bytes)")
    try:
        return np.load(path, allow_pickle=False)
    except ValueError as e:
        if "allow_pickle" not in str(e):
            raise DataError(path, f"cannot read .npy: {e}") from None
    except Exception as e:
        raise DataError(path, f"cannot read .npy: {e}") from None
    if not allow_pickle:
        raise DataError(path, "holds a pickled object (idtracker.ai dict); unpickling can run "
                        "code, so pass allow_pickle=True only for a file you trust")
    try:
        return np.load(path, allow_pickle=True)
    except Exception as e:
        raise DataError(path, f"cannot unpickle .npy: {e}") from None


def read_npy(path: Path, *, fps: float | None = None, units: str | None = None,
             allow_pickle: bool = False, **opts: Any) -> Trajectory:
    """Read an idtracker.ai ``trajectories.npy`` (dict) or a plain (T, N, 2) array."""
    obj = _load_npy(path, allow_pickle)
    meta: dict[str, Any] = {}
    if isinstance(obj, np.ndarray) and obj.dtype == object and obj.shape == ():
        obj = obj.item()
    if isinstance(obj, dict):
        if "trajectories" not in obj:
            raise DataError(path, f"dict has no 'trajectories' key (keys {sorted(map(str, obj))})")
        meta = obj
        obj = obj["trajectories"]
    try:
        px = np.asarray(obj, dtype=float)
    except (TypeError, ValueError):
        raise DataError(path, "'trajectories' is not a numeric array") from None
    if px.ndim != 3 or px.shape[-1] != 2:
        raise DataError(path, f"'trajectories' must have shape (T, N, 2), got {px.shape}")
    u, scale = metres_per_unit(path, "px" if units is None else units, "px",
                               opts.get("px_per_m"))
    pos = px * scale
    cal: dict[str, Any] = {"units": u, "metres_per_unit": scale, "flip_y": False}
    if u == "px" and opts.get("image_height_px") is not None:
        cal.update(flip_y=True, image_height_px=float(opts["image_height_px"]))
        pos[..., 1] = (cal["image_height_px"] - px[..., 1]) * scale
    if u == "px":
        cal["px_per_m"] = 1.0 / scale
    pos = clean_positions(path, pos, [f"agent {j + 1}" for j in range(px.shape[1])])
    file_fps = meta.get("frames_per_second")
    if fps is None and file_fps is None:
        raise DataError(path, "no 'frames_per_second' in the file: pass fps=")
    fps = check_fps(path, fps if fps is not None else file_fps)
    q = meta.get("id_probabilities")
    if q is not None:
        try:
            q = np.asarray(q, dtype=float).reshape(px.shape[:2])
        except (TypeError, ValueError):
            raise DataError(path, f"'id_probabilities' shape {np.shape(q)} does not match "
                            f"trajectories {px.shape[:2]}") from None
    prov: dict[str, Any] = {"source": str(path), "format": "idtrackerai", "calibration": cal}
    if meta.get("body_length") is not None:
        try:
            prov["body_length_px"] = float(meta["body_length"])
        except (TypeError, ValueError):
            pass
    return Trajectory(positions=pos, fps=fps, provenance=prov, quality=q)
