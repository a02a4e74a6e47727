"""Controller architectures, genome <-> weights, and the self-describing file format.

Genomes are scaled weights: each block is multiplied by ``1/sqrt(fan_in)`` (biases by 1)
to give the network's weights, so a genome drawn from N(0, 1) is a well-conditioned
network (tanh units neither saturated nor silent) and one optimiser step size suits
every layer. ``unpack`` and saved files hold the effective weights.

A saved controller is one ``.npz`` that numpy alone can read on a robot: named weight
arrays (``W1``, ``b1``, ... in their natural, untransposed shapes), the ESN's fixed
``Wres``, the flat ``genome``, and ``meta`` — a JSON string with the architecture,
the forward equations, the input layout and normalisation, the output limits, the
arena, the frame rate and where the controller came from.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import _json_default, write_atomic
from ..limits import MotionLimits
from ..perception import Normalisation
from .network import ESN, MLP, as_weights, n_params

KINDS = {"mlp": MLP, "esn": ESN}
FORMAT = "lure-controller/1"
EQUATIONS = {
    "mlp": "y = tanh(W2 @ tanh(W1 @ x + b1) + b2)",
    "esn": ("r = (1 - leak) * r + leak * tanh(Win @ x + Wres @ r + Wfb @ y_prev); "
            "y = tanh(Wout @ r + Woo @ y_prev + bout); r and y_prev start at 0"),
}
ACTION = ("v = clip(v + dv_max * y[0], 0, v_max); w = clip(w + dw_max * y[1], -w_max, w_max); "
          "heading += w * dt; position += v * dt * (cos heading, sin heading)")


@dataclass(frozen=True)
class ControllerSpec:
    """Architecture of an MLP (``n_hidden`` tanh units) or ESN (reservoir of ``n_hidden``)."""

    kind: str
    n_inputs: int
    n_hidden: int = 100
    leak: float = 0.3
    spectral_radius: float = 0.9
    density: float = 0.1
    reservoir_seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown controller {self.kind!r}; expected one of {sorted(KINDS)}")

    @property
    def code(self) -> int:
        return KINDS[self.kind]

    @property
    def n_params(self) -> int:
        return n_params(self.code, self.n_inputs, self.n_hidden)

    @cached_property
    def reservoir(self) -> np.ndarray:
        """The fixed ESN reservoir Wres (R, R), spectral radius ``spectral_radius``."""
        if self.kind != "esn":
            return np.zeros((1, 1))
        rng = np.random.default_rng(self.reservoir_seed)
        r = self.n_hidden
        w = rng.normal(size=(r, r)) * (rng.random((r, r)) < self.density)
        rho = np.max(np.abs(np.linalg.eigvals(w)))
        return w * (self.spectral_radius / rho)

    @cached_property
    def reservoir_t(self) -> np.ndarray:
        return np.ascontiguousarray(self.reservoir.T)

    def layout(self) -> list[tuple[str, tuple[int, ...], bool, float]]:
        """(name, natural shape, stored transposed, genome scale) of each block, in order."""
        n, h = self.n_inputs, self.n_hidden
        a, b, c = n ** -0.5, h ** -0.5, 2 ** -0.5
        if self.kind == "mlp":
            return [("W1", (h, n), True, a), ("b1", (h,), False, 1.0),
                    ("W2", (2, h), False, b), ("b2", (2,), False, 1.0)]
        return [("Win", (h, n), True, a), ("Wfb", (h, 2), True, c), ("Wout", (2, h), False, b),
                ("Woo", (2, 2), False, c), ("bout", (2,), False, 1.0)]

    @cached_property
    def scales(self) -> np.ndarray:
        """Per-gene factor from genome to weight (n_params,)."""
        return np.concatenate([np.full(int(np.prod(shape)), scale)
                               for _, shape, _, scale in self.layout()])

    def weights(self, genomes: np.ndarray) -> np.ndarray:
        """The float32 weight vectors (P, n_params) the kernels compute with."""
        genomes = np.atleast_2d(np.asarray(genomes, dtype=float))
        if genomes.shape[1] != self.n_params:
            raise ValueError(f"genomes must be (P, {self.n_params}), got {genomes.shape}")
        return as_weights(genomes * self.scales)

    def unpack(self, genome: np.ndarray) -> dict[str, np.ndarray]:
        """Named weight arrays (natural shapes) of one genome."""
        genome = np.asarray(genome, dtype=float)
        if genome.shape != (self.n_params,):
            raise ValueError(f"genome has shape {genome.shape}, expected ({self.n_params},)")
        out, i = {}, 0
        for name, shape, transposed, scale in self.layout():
            size = int(np.prod(shape))
            block = genome[i:i + size] * scale
            out[name] = block.reshape(shape[::-1]).T.copy() if transposed else block.reshape(shape)
            i += size
        return out

    def pack(self, weights: dict[str, np.ndarray]) -> np.ndarray:
        """Inverse of ``unpack``."""
        parts = []
        for name, shape, transposed, scale in self.layout():
            w = np.asarray(weights[name], dtype=float)
            if w.shape != shape:
                raise ValueError(f"{name} has shape {w.shape}, expected {shape}")
            parts.append((w.T if transposed else w).ravel() / scale)
        return np.concatenate(parts)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Controller:
    """An evolved controller with everything needed to run it elsewhere."""

    spec: ControllerSpec
    genome: np.ndarray
    normalisation: Normalisation
    limits: MotionLimits
    fps: float = 15.0
    info: dict[str, Any] = field(default_factory=dict)

    def meta(self) -> dict[str, Any]:
        from ..perception import __doc__ as perception_doc
        return {
            "format": FORMAT,
            "architecture": self.spec.to_dict(),
            "equations": EQUATIONS[self.spec.kind],
            "action": ACTION,
            "inputs": " ".join((perception_doc or "").split()),
            "normalisation": self.normalisation.to_dict(),
            "limits": self.limits.to_dict(),
            "fps": self.fps,
            "info": self.info,
        }

    def save(self, path: str | Path) -> Path:
        """Write the controller atomically as a self-describing ``.npz``."""
        path = Path(path)
        arrays = self.spec.unpack(self.genome)
        if self.spec.kind == "esn":
            arrays["Wres"] = self.spec.reservoir
        arrays["genome"] = np.asarray(self.genome, dtype=float)
        arrays["meta"] = np.array(json.dumps(self.meta(), default=_json_default))
        return write_atomic(path, lambda f: np.savez(f, **arrays))

    @classmethod
    def load(cls, path: str | Path) -> Controller:
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                genome = z["genome"]
        except (OSError, KeyError, ValueError) as e:
            raise ValueError(f"{path}: not a lure controller file ({e})") from e
        if meta.get("format") != FORMAT:
            raise ValueError(f"{path}: unknown controller format {meta.get('format')!r}")
        spec = ControllerSpec(**meta["architecture"])
        return cls(spec, genome, Normalisation(**meta["normalisation"]),
                   MotionLimits(**meta["limits"]), meta["fps"], meta.get("info", {}))

