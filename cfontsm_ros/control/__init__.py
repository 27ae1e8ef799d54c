"""The control core: the five control laws behind one interface (:mod:`.controllers`), their parts
(fractional operators, manifold, reaching law, TDE, differentiator), gain specifications and
reference trajectories. Plain numpy and scipy, no ROS; imports nothing else of the package.
"""

from .controllers import CONTROLLERS, Controller, make_controller
from .errors import ControlError, NonFiniteInputError, NumericalFault, ParameterError
from .fractional import Derivative, GrunwaldLetnikov, Integral

__all__ = [
    "CONTROLLERS", "Controller", "make_controller", "ControlError", "NonFiniteInputError",
    "NumericalFault", "ParameterError", "Derivative", "GrunwaldLetnikov", "Integral",
]
