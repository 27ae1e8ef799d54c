"""Control core: plain numpy/scipy, no ROS. See :mod:`.controllers` for the interface."""

from .controllers import CONTROLLERS, Controller, make_controller
from .errors import ControlError, NonFiniteInputError, NumericalFault, ParameterError
from .fractional import Derivative, GrunwaldLetnikov, Integral

__all__ = [
    "CONTROLLERS", "Controller", "make_controller", "ControlError", "NonFiniteInputError",
    "NumericalFault", "ParameterError", "Derivative", "GrunwaldLetnikov", "Integral",
]
