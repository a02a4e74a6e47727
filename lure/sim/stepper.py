"""Robots advanced one frame at a time, for closed loops with reactive fish.

The kinematic simulation's replay rollout fuses every frame into one kernel; a closed
loop needs the frames one by one. A ``Stepper`` holds a population's controller state
and pose; backends (kinematic, physics) implement ``advance`` — what the robot's body
does with the controller's outputs.
"""

from __future__ import annotations

import numpy as np

from ..controllers import ControllerSpec
from ..controllers.network import as_weights, step_batch
from ..geometry import arena_code
from ..perception import Normalisation, perceive_batch
from .base import Scenario


class Stepper:
    """A population of controlled robots advanced one frame at a time (for closed loops).

    ``step(others_xy, others_cs)`` takes what each robot perceives this frame, (P, M, 2)
    positions and (P, M, 2) heading vectors, and moves the robots; ``xy`` and ``heading``
    are their poses now. Backends implement ``advance(outputs)``.
    """

    def __init__(self, spec: ControllerSpec, genomes: np.ndarray, scenario: Scenario,
                 normalisation: Normalisation):
        scenario.check(spec)
        self.spec, self.weights = spec, spec.weights(genomes)
        p_count = self.weights.shape[0]
        self.arena = arena_code(scenario.trial.arena)
        self.norm = normalisation.array()
        self.dt = scenario.trial.dt
        x, y, h, v, w = scenario.init
        self.state = np.tile([x, y, h, v, v, w, w], (p_count, 1)).astype(float)
        self.r = np.zeros((p_count, spec.n_hidden), np.float32)
        self.y = np.zeros((p_count, 2))
        self.inputs = np.empty((p_count, spec.n_inputs))
        self.wres = as_weights(spec.reservoir_t)

    @property
    def xy(self) -> np.ndarray:
        return self.state[:, :2]

    @property
    def heading(self) -> np.ndarray:
        return self.state[:, 2]

    def outputs(self, perceived: np.ndarray, others_xy: np.ndarray, others_cs: np.ndarray
                ) -> np.ndarray:
        """Controller outputs (P, 2) for robots perceived at ``perceived`` (P, 7)."""
        perceive_batch(perceived, np.ascontiguousarray(others_xy),
                       np.ascontiguousarray(others_cs), self.arena[0], self.arena[1], self.norm,
                       self.inputs)
        s = self.spec
        step_batch(s.code, self.weights, s.n_inputs, s.n_hidden, self.inputs, self.wres, s.leak,
                   self.r, self.y)
        return self.y

    def step(self, others_xy: np.ndarray, others_cs: np.ndarray) -> None:
        self.advance(self.outputs(self.state, others_xy, others_cs))

    def advance(self, outputs: np.ndarray) -> None:
        raise NotImplementedError
