"""lure: evolve neural controllers for a robotic zebrafish lure."""

from .arena import RingArena, SquareArena, fit_arena, fit_ring, fit_square
from .errors import DataError
from .trajectory import FISH, ROBOT, Trajectory

__all__ = ["FISH", "ROBOT", "DataError", "RingArena", "SquareArena", "Trajectory",
           "fit_arena", "fit_ring", "fit_square"]
__version__ = "0.1.0"
