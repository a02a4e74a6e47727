"""Burst-and-coast zebrafish model (after Calovi et al. 2018), batch and live."""

from .live import LiveFishGroup, run_live
from .model import FPS, MODEL_VERSION, simulate
from .params import FishParams, calibrated, load_params

__all__ = ["FPS", "MODEL_VERSION", "FishParams", "LiveFishGroup", "calibrated", "load_params",
           "run_live", "simulate"]
