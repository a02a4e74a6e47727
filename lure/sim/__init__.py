"""Simulations a robot controller is evaluated in: kinematic, and MuJoCo physics."""

from .base import Scenario, Simulation, make_scenario
from .kinematic import KinematicSimulation

__all__ = ["KinematicSimulation", "Scenario", "Simulation", "make_scenario"]
