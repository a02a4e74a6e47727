"""Parameters of the burst-and-coast fish model, in SI units (metres, seconds, radians).

The defaults are a zebrafish-scaled starting point (Calovi et al. 2018's rummy-nose tetra
values converted from cm to m and shortened in time); ``calibrated()`` returns the values
fitted to the papaspyros2019 fish-only trials, stored in ``data/fish_params.json``.
"""

from __future__ import annotations

import json
import warnings
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

DATA_DIR = Path(__file__).resolve().parents[2] / "data"
PARAMS_PATH = DATA_DIR / "fish_params.json"
RING_PATH = DATA_DIR / "ring_arena.json"


@dataclass(frozen=True)
class FishParams:
    """Burst-and-coast model parameters (see ``docs/fishmodel.md`` for the equations)."""

    # kick peak speed: v = v_min + v_mean * Gamma(3, 1/3), redrawn above v_cut (m/s)
    v_mean: float = 0.12
    v_min: float = 0.01
    v_cut: float = 0.45
    p_mem: float = 0.5  # probability of reusing a previous peak speed ...
    p_copy: float = 0.2  # ... of which this fraction copies the most influential neighbour's
    # kick duration: tau = tau_min + (tau_mean - tau_min) * Gamma(2, 1/2) (s)
    tau_min: float = 0.1
    tau_mean: float = 0.3
    tau0: float = 0.25  # speed relaxation time within a kick, v(t) = v exp(-t/tau0) (s)
    # heading change at a kick
    gamma_rand: float = 0.3  # rad, random turn amplitude
    alpha_wall: float = 0.66  # random turn reduction near a wall
    gamma_wall: float = 0.23  # rad, wall avoidance
    l_wall: float = 0.03  # m, wall interaction range
    gamma_att: float = 0.3  # rad, attraction
    d0_att: float = 0.04  # m, attraction/repulsion balance distance
    d1_att: float = 0.03  # m, attraction distance scale
    l_att: float = 0.15  # m, attraction range
    gamma_ali: float = 0.3  # rad, alignment
    l_ali: float = 0.15  # m, alignment range
    n_neighbours: int = 2  # number of most influential neighbours summed
    margin: float = 0.005  # m, closest approach of a fish centre to a wall
    noise: float = 0.002  # m, s.d. of Gaussian tracking noise added to output positions

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not np.isfinite(v):
                raise ValueError(f"FishParams.{f.name} must be finite, got {v}")
        if self.tau_min <= 0 or self.tau0 <= 0 or self.tau_mean < self.tau_min:
            raise ValueError("need 0 < tau_min <= tau_mean and tau0 > 0")
        if self.v_cut <= self.v_min or self.n_neighbours < 0:
            raise ValueError("need v_cut > v_min and n_neighbours >= 0")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> FishParams:
        known = {f.name: f.type for f in fields(cls)}
        unknown = set(d) - set(known)
        if unknown:
            raise ValueError(f"unknown fish-model parameters {sorted(unknown)}")
        return cls(**{k: (int(v) if k == "n_neighbours" else float(v)) for k, v in d.items()})

    def kernel_array(self) -> np.ndarray:
        """The parameters in ``KERNEL_ORDER``, as float64, for the numba kernel."""
        return np.array([float(getattr(self, k)) for k in KERNEL_ORDER])

    def with_values(self, **kw: float) -> FishParams:
        return replace(self, **kw)


KERNEL_ORDER: tuple[str, ...] = tuple(f.name for f in fields(FishParams))

# the parameters CMA-ES fits, with their search bounds (lo, hi)
BOUNDS: dict[str, tuple[float, float]] = {
    "v_mean": (0.02, 0.40), "v_min": (0.0, 0.08), "p_mem": (0.0, 0.95), "p_copy": (0.0, 1.0),
    "tau_min": (0.03, 0.40), "tau_mean": (0.05, 1.0), "tau0": (0.03, 1.5),
    "gamma_rand": (0.05, 1.2), "alpha_wall": (0.0, 1.0), "gamma_wall": (0.0, 1.5),
    "l_wall": (0.005, 0.08), "gamma_att": (0.0, 1.5), "d0_att": (0.0, 0.15),
    "d1_att": (0.01, 0.2), "l_att": (0.02, 0.5), "gamma_ali": (0.0, 1.5), "l_ali": (0.02, 0.5),
    "noise": (0.0, 0.005),
}


def load_params(path: str | Path) -> FishParams:
    """Parameters from a JSON file: either a bare mapping or ``{"params": {...}, ...}``."""
    d = json.loads(Path(path).read_text())
    return FishParams.from_dict(d.get("params", d) if isinstance(d, dict) else d)


def calibrated() -> FishParams:
    """The calibrated parameters of ``data/fish_params.json`` (defaults if it is missing)."""
    if PARAMS_PATH.exists():
        return load_params(PARAMS_PATH)
    warnings.warn(f"{PARAMS_PATH} not found; using uncalibrated default fish parameters",
                  stacklevel=2)
    return FishParams()
