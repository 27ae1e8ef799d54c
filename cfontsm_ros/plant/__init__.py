"""Plant models (no ROS): link dynamics, the cable-driven arm, actuator, encoders, disturbance.
Imports nothing else of the package.
"""

from .actuator import Actuator
from .arm import BaseArm, TwoLinkArm
from .cable import CableDrivenArm, CableParameters, changed, reference_arm
from .disturbance import Disturbance
from .rigid import RigidArmPlant
from .sensors import Encoder

__all__ = ["Actuator", "BaseArm", "TwoLinkArm", "CableDrivenArm", "CableParameters", "Disturbance",
           "RigidArmPlant", "Encoder", "changed", "reference_arm"]
