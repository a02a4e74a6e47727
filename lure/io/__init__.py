"""Readers and writer for tracked trajectories.

``load(path)`` reads a file (one Trajectory) or a folder of trials (a list, in natural
trial order); ``load_trials`` always returns a list; ``save`` writes the project's
plain CSV, which ``load`` reads back with the same fps, arena, roles and provenance.
Formats: ``idtracker`` (``.txt``/``.mat``), ``cats``, ``collignon``, ``idtrackerai``
(``.npy``) and ``csv``; see each module's docstring. Bad input raises ``DataError``.
"""

from ..errors import DataError
from .api import FORMATS, detect_format, load, load_trials
from .idtracker import DEFAULT_FPS, DEFAULT_PX_PER_M, RIG_IMAGE_PX
from .plaincsv import save

__all__ = ["DEFAULT_FPS", "DEFAULT_PX_PER_M", "FORMATS", "RIG_IMAGE_PX", "DataError",
           "detect_format", "load", "load_trials", "save"]
