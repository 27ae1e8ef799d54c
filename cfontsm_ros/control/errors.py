"""Errors raised by the control core. Every one means: command zero torque and report it."""


class ControlError(Exception):
    """Base of the control core's errors."""


class ParameterError(ControlError, ValueError):
    """A gain or setting outside its allowed range; names the parameter, value and range."""

    def __init__(self, name: str, value, allowed: str):
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"parameter '{name}' = {value!r}: {allowed}")


class NonFiniteInputError(ControlError, ValueError):
    """An input (time, position, reference...) held NaN or Inf; the state was not touched."""

    def __init__(self, name: str, value):
        self.name, self.value = name, value
        super().__init__(f"non-finite input '{name}': {value!r}")


class NumericalFault(ControlError, ArithmeticError):
    """The law produced a non-finite torque (finite but huge inputs overflowed).

    The internal state may hold Inf; call ``reset()`` before the next ``update()``.
    """
