"""Motor side <-> joint side of each drive: direction, ratio and encoder zero.

``ratio`` is motor turns per joint turn (reducer times cable pulley), ``direction`` +1 or -1
says whether a positive motor turn is a positive joint turn, and ``offset`` is the motor
position (rad, motor side) at joint zero. An ideal, lossless transmission::

    q = direction (theta - offset) / ratio        dq = direction omega / ratio
    tau_joint = direction ratio tau_motor          tau_motor = direction tau_joint / ratio
"""

from __future__ import annotations

import math

import numpy as np


class Transmission:
    """Per-drive conversion, vectorised over the drives; all arguments are sequences."""

    def __init__(self, direction, ratio, offset):
        self.direction = np.asarray(direction, float)
        self.ratio = np.asarray(ratio, float)
        self.offset = np.asarray(offset, float)
        n = len(self.direction)
        if self.ratio.shape != (n,) or self.offset.shape != (n,):
            raise ValueError(f"direction, ratio and offset need one value per drive, got "
                             f"{self.direction.tolist()}, {self.ratio.tolist()}, {self.offset.tolist()}")
        if not set(self.direction.tolist()) <= {1.0, -1.0}:
            raise ValueError(f"direction must be +1 or -1, got {self.direction.tolist()}")
        if not all(r > 0 and math.isfinite(r) for r in self.ratio):
            raise ValueError(f"ratio must be finite and > 0, got {self.ratio.tolist()}")
        if not np.isfinite(self.offset).all():
            raise ValueError(f"offset must be finite, got {self.offset.tolist()}")
        self._k = self.direction / self.ratio  # joint per motor

    def position_to_joint(self, theta: np.ndarray) -> np.ndarray:
        return self._k * (theta - self.offset)

    def position_to_motor(self, q: np.ndarray) -> np.ndarray:
        return q / self._k + self.offset

    def velocity_to_joint(self, omega: np.ndarray) -> np.ndarray:
        return self._k * omega

    def velocity_to_motor(self, dq: np.ndarray) -> np.ndarray:
        return dq / self._k

    def torque_to_joint(self, tau_motor: np.ndarray) -> np.ndarray:
        return tau_motor / self._k

    def torque_to_motor(self, tau_joint: np.ndarray) -> np.ndarray:
        return self._k * tau_joint
