"""Neural controllers: an MLP and an echo state network, batched over a population."""

from .network import ESN, MLP, step_batch
from .spec import Controller, ControllerSpec

__all__ = ["ESN", "MLP", "Controller", "ControllerSpec", "step_batch"]
