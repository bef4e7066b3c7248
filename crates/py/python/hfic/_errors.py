"""The exceptions of hfic. The native module raises these (it imports them from here)."""


class HficError(Exception):
    """Base class of every error hfic raises; the message is the Rust library's."""


class ModelError(HficError):
    """A URDF or model option that cannot be loaded (parse error, unsupported joint, bad inertia,
    unknown locked joint, ...)."""


class ModelFileError(ModelError, OSError):
    """A model file (URDF, surface mesh) cannot be read (missing, unreadable)."""


class InputError(HficError, ValueError):
    """An argument of an algorithm is wrong: shape, non-finite entry, unknown frame name."""


class NumericalError(HficError, ArithmeticError):
    """A computation failed on valid input: overflow to a non-finite result, or a mass matrix
    that is not positive definite."""


class ScenarioError(HficError, ValueError):
    """A scenario that cannot be used: TOML syntax, an unknown key, a wrong type, a value out
    of range, or a surface or law that cannot be built from it. The message names the file and
    the key."""


class ScenarioFileError(ScenarioError, OSError):
    """The scenario file cannot be read (missing, unreadable)."""


class SimulationError(HficError):
    """A simulation could not be set up or run (lwr-sim); a law failing during a run is not an
    error, it is reported in the run's ``error``."""


for _cls in (HficError, ModelError, ModelFileError, InputError, NumericalError, ScenarioError,
             ScenarioFileError, SimulationError):
    _cls.__module__ = "hfic"  # shown as hfic.InputError in tracebacks
del _cls

__all__ = ["HficError", "ModelError", "ModelFileError", "InputError", "NumericalError",
           "ScenarioError", "ScenarioFileError", "SimulationError"]
