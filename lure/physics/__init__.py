"""MuJoCo physics: the tank, the magnet-coupled robot lure and replayed fish."""

from .model import compile_model, compose
from .params import PhysicsParams
from .physics import LurePhysics
from .randomise import NOMINAL, Randomisation
from .simulation import PhysicsError, PhysicsSimulation

__all__ = ["NOMINAL", "LurePhysics", "PhysicsError", "PhysicsParams", "PhysicsSimulation",
           "Randomisation", "compile_model", "compose"]
