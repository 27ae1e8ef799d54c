"""Plant models (no ROS): the 2-link arm's link dynamics and simulators built on it."""

from .arm import TwoLinkArm
from .rigid import RigidArmPlant

__all__ = ["TwoLinkArm", "RigidArmPlant"]
