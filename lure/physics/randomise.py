"""Domain randomisation for transfer studies: one seed fixes every draw.

Each draw scales physical parameters by a factor log-uniform in [1/(1+r), 1+r] (so
"+-30 %" is symmetric on a log scale), draws a control latency in whole frames and sets
the tracking noise the controller's perception receives.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .params import PhysicsParams

SCALED = {  # randomised field -> relative range
    "lure_mass": "mass",
    "lure_drag": "drag",
    "coupling_stiffness": "coupling",
    "coupling_force": "coupling_limit",
    "coupling_torque": "coupling_limit",
    "motor_kv": "motor_gain",
    "motor_torque": "motor_limit",
    "motor_max_speed": "motor_limit",
    "wheel_friction": "friction",
}


@dataclass(frozen=True)
class Randomisation:
    mass: float = 0.3
    drag: float = 0.5
    coupling: float = 0.3
    coupling_limit: float = 0.3
    motor_gain: float = 0.3
    motor_limit: float = 0.2
    friction: float = 0.3
    latency_frames: int = 2  # latency drawn uniformly in 0..latency_frames
    tracking_noise: float = 0.002  # m, sd of Gaussian noise on perceived positions

    def draw(self, base: PhysicsParams, rng: np.random.Generator
             ) -> tuple[PhysicsParams, int]:
        """Randomised parameters and a control latency (frames)."""
        changes = {}
        for name, key in SCALED.items():
            r = getattr(self, key)
            f = float(np.exp(rng.uniform(-np.log1p(r), np.log1p(r)))) if r > 0 else 1.0
            changes[name] = getattr(base, name) * f
        latency = int(rng.integers(0, self.latency_frames + 1))
        return base.with_(**changes), latency

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


NOMINAL = Randomisation(mass=0, drag=0, coupling=0, coupling_limit=0, motor_gain=0,
                        motor_limit=0, friction=0, latency_frames=0, tracking_noise=0)
