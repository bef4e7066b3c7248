"""hfic: the rigid-body dynamics of the hfic Rust workspace, with numpy arrays in and out.

>>> import hfic
>>> m = hfic.Model.from_urdf("models/lwr4plus.urdf", tool_frame="lwr_tool_tip")
>>> m.gravity(m.nq * [0.0]).shape
(7,)

Every algorithm validates its inputs; errors are :class:`HficError` subclasses carrying the Rust
library's message (wrong shapes and non-finite entries are :class:`InputError`, also a
``ValueError``).
"""
from ._errors import HficError, InputError, ModelError, ModelFileError, NumericalError
from ._native import Model, __version__

__all__ = ["Model", "HficError", "ModelError", "ModelFileError", "InputError", "NumericalError",
           "__version__"]
