"""hfic: the rigid-body dynamics of the hfic Rust workspace, with numpy arrays in and out."""
from os import PathLike
from typing import Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

__version__: str

class HficError(Exception):
    """Base class of every error hfic raises; the message is the Rust library's."""

class ModelError(HficError):
    """A URDF or model option that cannot be loaded."""

class ModelFileError(ModelError, OSError):
    """The URDF file cannot be read."""

class InputError(HficError, ValueError):
    """An argument of an algorithm is wrong: shape, non-finite entry, unknown frame name."""

class NumericalError(HficError, ArithmeticError):
    """A computation failed on valid input (overflow, mass matrix not positive definite)."""

Vector = NDArray[np.float64]
Matrix = NDArray[np.float64]

class Model:
    """A robot model loaded from URDF, with its own workspace (calls allocate only their outputs).

    Conventions: SI units, gravity (0, 0, -9.81) m/s², one coordinate per movable joint
    (nq = nv), spatial vectors [linear; angular], Jacobians in world axes at the frame origin
    (Pinocchio's LOCAL_WORLD_ALIGNED). Vector arguments take anything numpy converts to float64
    with shape (nv,); a wrong shape or a non-finite entry raises InputError.
    """

    @staticmethod
    def from_urdf(
        path: Union[str, PathLike[str]],
        tool_frame: Optional[str] = None,
        locked: Optional[Union[Sequence[str], Mapping[str, float]]] = None,
        mimic_as_independent: bool = False,
        strict: bool = False,
    ) -> "Model":
        """Load a URDF file.

        tool_frame: default frame of the frame methods. locked: joints removed and frozen (a list of
        names, locked at 0, or a dict name -> position), as Pinocchio's buildReducedModel.
        mimic_as_independent: load <mimic> joints as independent joints (Pinocchio's behaviour;
        otherwise ModelError). strict: reject inertias violating the triangle inequality.
        Raises ModelFileError (unreadable file), ModelError, InputError (unknown tool_frame).
        """
    @staticmethod
    def from_urdf_string(
        urdf: str,
        tool_frame: Optional[str] = None,
        locked: Optional[Union[Sequence[str], Mapping[str, float]]] = None,
        mimic_as_independent: bool = False,
        strict: bool = False,
    ) -> "Model":
        """Load a model from URDF text; the options are those of from_urdf."""
    @property
    def name(self) -> str:
        """The robot's name (URDF <robot name>)."""
    @property
    def nq(self) -> int:
        """Number of position coordinates (= nv)."""
    @property
    def nv(self) -> int:
        """Number of velocity coordinates."""
    @property
    def joint_names(self) -> list[str]:
        """The movable joints, in coordinate order."""
    @property
    def frame_names(self) -> list[str]:
        """Every frame (links, joints, user frames), in id order."""
    @property
    def tool_frame(self) -> Optional[str]:
        """The default frame of the frame methods, or None."""
    @property
    def warnings(self) -> list[str]:
        """What the loader warned about (mimic joints loaded as independent, massless links, ...)."""
    @property
    def lower_limits(self) -> Vector:
        """Lower position limits (nv,)."""
    @property
    def upper_limits(self) -> Vector:
        """Upper position limits (nv,)."""
    @property
    def velocity_limits(self) -> Vector:
        """Velocity limits (nv,)."""
    @property
    def effort_limits(self) -> Vector:
        """Effort limits (nv,)."""
    def rnea(self, q: ArrayLike, v: ArrayLike, a: ArrayLike) -> Vector:
        """Inverse dynamics: tau = M(q) a + C(q, v) v + g(q), shape (nv,)."""
    def crba(self, q: ArrayLike) -> Matrix:
        """Joint-space mass matrix M(q), full and symmetric, shape (nv, nv)."""
    def coriolis_matrix(self, q: ArrayLike, v: ArrayLike) -> Matrix:
        """Coriolis matrix C(q, v) (Christoffel-consistent: dM/dt = C + C^T), shape (nv, nv)."""
    def gravity(self, q: ArrayLike) -> Vector:
        """Generalized gravity g(q), shape (nv,)."""
    def aba(self, q: ArrayLike, v: ArrayLike, tau: ArrayLike) -> Vector:
        """Forward dynamics (articulated-body algorithm): the acceleration under tau, shape (nv,)."""
    def frame_placement(self, q: ArrayLike, frame: Optional[str] = None) -> Matrix:
        """Placement of a frame in the world, 4 x 4 homogeneous [[R, p], [0, 1]] (R: frame -> world
        coordinates). frame defaults to the tool frame; an unknown name raises InputError listing
        the frames."""
    def frame_jacobian(self, q: ArrayLike, frame: Optional[str] = None) -> Matrix:
        """Frame Jacobian (6, nv): rows [linear; angular] in world axes at the frame origin
        (LOCAL_WORLD_ALIGNED). frame defaults to the tool frame."""
    def frame_jdot_qd(self, q: ArrayLike, v: ArrayLike, frame: Optional[str] = None) -> Vector:
        """dJ/dt(q, v) v, shape (6,): classical acceleration of the frame origin and angular
        acceleration at zero joint acceleration, world axes (Pinocchio's
        getFrameClassicalAcceleration, LOCAL_WORLD_ALIGNED). frame defaults to the tool frame."""
