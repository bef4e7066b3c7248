//! The crate's error type: every entry point returns [`Result`] instead of panicking.

/// Errors of model loading and of the algorithms' input validation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RbdError {
    /// The URDF could not be read or parsed; carries the parser's message.
    #[error("malformed URDF: {message}")]
    Urdf {
        /// The message of the XML/URDF parser.
        message: String,
    },
    /// The URDF file could not be read.
    #[error("cannot read URDF file '{path}': {source}")]
    Io {
        /// The path given.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A joint type or feature this crate does not model.
    #[error("joint '{joint}': {what} is not supported (supported: revolute, continuous, prismatic, fixed)")]
    Unsupported {
        /// Name of the joint.
        joint: String,
        /// What is unsupported (e.g. "type floating", "mimic").
        what: String,
    },
    /// The links and joints do not form a single tree.
    #[error("URDF kinematic tree: {message}")]
    Topology {
        /// What is wrong (unknown link, several roots, cycle, duplicate name).
        message: String,
    },
    /// A numeric URDF value that makes no physical sense.
    #[error("{element} '{name}': {what}")]
    InvalidValue {
        /// "link", "joint" or "frame".
        element: &'static str,
        /// Name of the element.
        name: String,
        /// What is wrong, with the value.
        what: String,
    },
    /// A link with negative mass.
    #[error("link '{link}': negative mass {mass} kg")]
    NegativeMass {
        /// Name of the link.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// A rotational inertia that is not positive semi-definite.
    #[error(
        "link '{link}': inertia tensor about the CoM is not positive semi-definite (eigenvalues {eigenvalues:?} kg m²)"
    )]
    InertiaNotPsd {
        /// Name of the link.
        link: String,
        /// Eigenvalues of the tensor, ascending.
        eigenvalues: [f64; 3],
    },
    /// Principal moments that violate the triangle inequality (strict loading only; otherwise a
    /// [`crate::ModelWarning`]).
    #[error(
        "link '{link}': principal moments {moments:?} kg m² violate the triangle inequality I1 + I2 >= I3"
    )]
    TriangleInequality {
        /// Name of the link.
        link: String,
        /// Principal moments, ascending.
        moments: [f64; 3],
    },
    /// A vector or matrix argument of the wrong size.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// The length the model requires.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A NaN or infinite entry in an argument.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// No frame of that name in the model.
    #[error("unknown frame '{name}'")]
    UnknownFrame {
        /// The name asked for.
        name: String,
    },
    /// A frame id out of range for this model.
    #[error("frame id {id} out of range (model has {nframes} frames)")]
    FrameIdOutOfRange {
        /// The id given.
        id: usize,
        /// Number of frames of the model.
        nframes: usize,
    },
    /// No movable joint of that name in the model.
    #[error("unknown joint '{name}' (movable joints: {known})")]
    UnknownJoint {
        /// The name asked for.
        name: String,
        /// The model's movable joints, comma separated.
        known: String,
    },
    /// A frame name that is already taken.
    #[error("frame '{name}' already exists")]
    DuplicateFrame {
        /// The name.
        name: String,
    },
    /// The mass matrix (or an articulated inertia) is not positive definite: usually a movable
    /// joint whose subtree has no mass or inertia about its axis.
    #[error(
        "mass matrix not positive definite: pivot {pivot} at joint '{joint}' (does its subtree have mass/inertia about the axis?)"
    )]
    NotPositiveDefinite {
        /// Movable joint where the factorisation failed.
        joint: String,
        /// The offending pivot.
        pivot: f64,
    },
    /// A getter read a stage of the workspace that no call has computed yet (or that a later
    /// call has overwritten), e.g. [`crate::cholesky::solve`] before a successful
    /// [`crate::cholesky::factor`], or a `terms` getter before [`crate::compute_all_terms`].
    #[error("{what} is not computed: call {needs} first")]
    NotComputed {
        /// What was read.
        what: &'static str,
        /// The call that computes it.
        needs: &'static str,
    },
    /// A workspace used with a model it was not built for.
    #[error(
        "workspace built for a model with nv = {ws_nv}, {ws_nframes} frames; this model has nv = {nv}, {nframes} frames"
    )]
    WorkspaceMismatch {
        /// nv of the workspace.
        ws_nv: usize,
        /// Frames of the workspace.
        ws_nframes: usize,
        /// nv of the model.
        nv: usize,
        /// Frames of the model.
        nframes: usize,
    },
}

/// Shorthand for `Result<T, RbdError>`.
pub type Result<T> = std::result::Result<T, RbdError>;
