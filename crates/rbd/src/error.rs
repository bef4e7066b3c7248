//! The crate's error type: every entry point returns [`Result`] instead of panicking.
//!
//! Numbers in messages are printed with [`Num`]: plain decimals for ordinary magnitudes,
//! scientific notation (`-1e300`) otherwise, never hundreds of digits.

use std::fmt;

/// A number as printed in error and warning messages: the shortest round-trip decimal for
/// magnitudes in \[1e-4, 1e7) (and 0), otherwise scientific notation (`1e300`, `1e-320`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || a == 0.0 || (1e-4..1e7).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Three numbers as `[a, b, c]` with [`Num`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num3(pub [f64; 3]);

impl fmt::Display for Num3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "[{}, {}, {}]", Num(self.0[0]), Num(self.0[1]), Num(self.0[2]))
    }
}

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
    #[error("link '{link}': negative mass {} kg", Num(*.mass))]
    NegativeMass {
        /// Name of the link.
        link: String,
        /// The mass found.
        mass: f64,
    },
    /// A rotational inertia that is not positive semi-definite.
    #[error(
        "link '{link}': inertia tensor about the CoM is not positive semi-definite (eigenvalues {} kg m²)", Num3(*.eigenvalues)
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
        "link '{link}': principal moments {} kg m² violate the triangle inequality I1 + I2 >= I3", Num3(*.moments)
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
    #[error("unknown frame '{name}' (frames: {known})")]
    UnknownFrame {
        /// The name asked for.
        name: String,
        /// The model's frames, comma separated (the first 20, then "… and N more").
        known: String,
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
        /// The model's movable joints, comma separated (the first 20, then "… and N more").
        known: String,
    },
    /// No link of that name in the model's tree (every URDF link, merged or not).
    #[error("unknown link '{name}' (links: {known})")]
    UnknownLink {
        /// The name asked for.
        name: String,
        /// The model's links, comma separated (the first 20, then "… and N more").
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
        "mass matrix not positive definite: pivot {} at joint '{joint}' (does its subtree have mass/inertia about the axis?)", Num(*.pivot)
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
    /// The URDF text is larger than [`crate::limits::MAX_URDF_BYTES`] (checked before parsing).
    #[error("URDF is {bytes} bytes; the limit is {limit} bytes")]
    UrdfTooLarge {
        /// Size of the text.
        bytes: usize,
        /// The limit.
        limit: usize,
    },
    /// The URDF text contains a NUL byte (not XML text; checked before parsing).
    #[error("URDF contains a NUL byte (line {line}, byte offset {offset}): not XML text")]
    UrdfNul {
        /// Line (1-based) of the first NUL byte.
        line: usize,
        /// Byte offset of the first NUL byte.
        offset: usize,
    },
    /// The URDF has a `<!DOCTYPE …>` declaration. A URDF needs no DTD, and DTDs (internal
    /// subsets, entity declarations) are not read: the loader refuses them before parsing
    /// instead of guessing where the parser would end them.
    #[error("URDF line {line}: <!DOCTYPE …> is not accepted (a URDF needs no DTD or entity declarations)")]
    UrdfDoctype {
        /// Line (1-based) of the declaration.
        line: usize,
    },
    /// An input file could not be read: missing is [`RbdError::Io`]; a device, FIFO or folder,
    /// a file over its kind's size limit (`hfic_io::Input::limit`) or one that is not UTF-8
    /// text is this error, naming the file.
    #[error(transparent)]
    Read(hfic_io::ReadError),
    /// The URDF nests elements deeper than [`crate::limits::MAX_URDF_DEPTH`] (checked by a scan
    /// of the text before the XML parser, whose recursion would otherwise overflow the stack).
    #[error("URDF nests elements deeper than {limit} levels (line {line})")]
    UrdfTooDeep {
        /// The limit.
        limit: usize,
        /// Line (1-based) of the element that exceeds it.
        line: usize,
    },
    /// A model parameter outside its documented physical range (see [`crate::limits`]).
    #[error("{element} '{name}': {quantity} {} is out of range ({bound})", Num(*.value))]
    OutOfRange {
        /// "link", "joint", "frame" or "model".
        element: &'static str,
        /// Name of the element.
        name: String,
        /// The quantity with its unit (e.g. `mass [kg]`, `origin xyz [m]`).
        quantity: &'static str,
        /// The value found.
        value: f64,
        /// The bound it violates, in words (e.g. "|x| <= 1e6").
        bound: &'static str,
    },
    /// A rotation matrix that is not orthonormal with determinant +1 (within
    /// [`crate::limits::ROTATION_TOL`]).
    #[error("{what}: not a rotation matrix (max |RᵀR − I| = {}, det = {})", Num(*.deviation), Num(*.det))]
    NotARotation {
        /// Which argument.
        what: &'static str,
        /// Largest entry of |RᵀR − I|.
        deviation: f64,
        /// Determinant.
        det: f64,
    },
    /// An algorithm's result overflowed to a non-finite value although its inputs were finite
    /// (e.g. q̇ ~ 1e155 squares past f64::MAX, or a near-zero articulated inertia). No result is
    /// returned; the workspace stage is marked not computed.
    #[error(
        "{what} overflowed (non-finite result from finite inputs: velocities, torques or forces too large for the model?)"
    )]
    Overflow {
        /// The result that overflowed.
        what: &'static str,
    },
    /// A model too large for the workspace's dense n × n buffers ([`crate::Workspace::try_new`]).
    #[error("model has nv = {nv}; dense workspaces are limited to nv <= {limit} (about {mib} MiB)")]
    ModelTooLarge {
        /// nv of the model.
        nv: usize,
        /// The limit ([`crate::limits::MAX_DENSE_NV`]).
        limit: usize,
        /// Memory the workspace would need \[MiB\].
        mib: usize,
    },
}

impl From<hfic_io::ReadError> for RbdError {
    /// A file that cannot be opened or read stays [`RbdError::Io`] (what callers match on for
    /// "no such file"); every other refusal is [`RbdError::Read`].
    fn from(e: hfic_io::ReadError) -> Self {
        match e {
            hfic_io::ReadError::Io { path, source, .. } => RbdError::Io { path, source },
            other => RbdError::Read(other),
        }
    }
}

/// Shorthand for `Result<T, RbdError>`.
pub type Result<T> = std::result::Result<T, RbdError>;
