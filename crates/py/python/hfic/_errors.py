"""The exceptions of hfic. The native module raises these (it imports them from here)."""


class HficError(Exception):
    """Base class of every error hfic raises; the message is the Rust library's."""


class ModelError(HficError):
    """A URDF or model option that cannot be loaded (parse error, unsupported joint, bad inertia,
    unknown locked joint, ...)."""


class ModelFileError(ModelError, OSError):
    """The URDF file cannot be read (missing, unreadable)."""


class InputError(HficError, ValueError):
    """An argument of an algorithm is wrong: shape, non-finite entry, unknown frame name."""


class NumericalError(HficError, ArithmeticError):
    """A computation failed on valid input: overflow to a non-finite result, or a mass matrix
    that is not positive definite."""


for _cls in (HficError, ModelError, ModelFileError, InputError, NumericalError):
    _cls.__module__ = "hfic"  # shown as hfic.InputError in tracebacks
del _cls

__all__ = ["HficError", "ModelError", "ModelFileError", "InputError", "NumericalError"]
