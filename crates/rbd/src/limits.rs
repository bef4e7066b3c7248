//! The documented bounds of the crate: what a model and its inputs may contain so that no
//! algorithm aborts, hangs or returns a non-finite result.
//!
//! - **URDF files**: regular files only, of at most [`MAX_URDF_BYTES`] bytes, read with
//!   `hfic_io::read_text` (devices, FIFOs and folders refused before reading:
//!   [`RbdError::Read`]).
//! - **URDF text** (checked by a streaming XML tokenizer before the XML parser sees it):
//!   at most [`MAX_URDF_BYTES`] bytes, no NUL byte, no `<!DOCTYPE>` and [`MAX_URDF_DEPTH`]
//!   levels of element nesting ([`RbdError::UrdfTooLarge`], [`RbdError::UrdfNul`],
//!   [`RbdError::UrdfDoctype`], [`RbdError::UrdfTooDeep`]); `quat_xyzw` finite and non-zero,
//!   `<limit>` values finite.
//! - **Model parameters** (at load and in every setter; [`RbdError::OutOfRange`] naming the link,
//!   joint or frame and the value): every number finite; lengths (joint origins, CoM offsets,
//!   frame offsets) `|x| <=` [`MAX_LENGTH`]; mass `<=` [`MAX_MASS`]; inertia entries
//!   `|I_ij| <=` [`MAX_INERTIA`]; subnormal masses and inertia entries (0 < |x| < 2.2e-308) are
//!   rejected; gravity `|g_i| <=` [`MAX_GRAVITY`]; inertia scale factors in
//!   \[[`MIN_INERTIA_SCALE`], [`MAX_INERTIA_SCALE`]\]; joint axes are normalised with a scaled
//!   norm (any finite non-zero axis); rotations orthonormal within [`ROTATION_TOL`]
//!   ([`RbdError::NotARotation`]); velocity and effort limits `>= 0`; lower < upper position limits.
//! - **Algorithm outputs**: every result is checked for finiteness (a cheap pass over the
//!   output only); a finite input whose result overflows (e.g. q̇ ~ 1e155) is
//!   [`RbdError::Overflow`] naming the result, never `Ok(NaN)`.
//! - **Workspace size**: [`crate::Workspace::try_new`] refuses models with nv >
//!   [`MAX_DENSE_NV`] ([`RbdError::ModelTooLarge`]); its dense buffers take about
//!   `(4 + 6) · 8 · nv²` bytes.
//!
//! [`RbdError::UrdfTooLarge`]: crate::RbdError::UrdfTooLarge
//! [`RbdError::UrdfTooDeep`]: crate::RbdError::UrdfTooDeep
//! [`RbdError::UrdfNul`]: crate::RbdError::UrdfNul
//! [`RbdError::UrdfDoctype`]: crate::RbdError::UrdfDoctype
//! [`RbdError::Read`]: crate::RbdError::Read
//! [`RbdError::OutOfRange`]: crate::RbdError::OutOfRange
//! [`RbdError::NotARotation`]: crate::RbdError::NotARotation
//! [`RbdError::Overflow`]: crate::RbdError::Overflow
//! [`RbdError::ModelTooLarge`]: crate::RbdError::ModelTooLarge

/// Largest URDF text accepted \[bytes\] (64 MiB): the file reader's limit for URDFs
/// (`hfic_io::Input::Urdf.limit()`), one number for the file and the text.
pub const MAX_URDF_BYTES: usize = hfic_io::Input::Urdf.limit() as usize;
/// Deepest element nesting accepted in a URDF (a real URDF nests about 5 levels).
pub const MAX_URDF_DEPTH: usize = 256;
/// Largest length accepted in a model: joint origins, CoM offsets, frame offsets \[m\].
pub const MAX_LENGTH: f64 = 1e6;
/// Largest link mass accepted \[kg\].
pub const MAX_MASS: f64 = 1e9;
/// Largest absolute inertia tensor entry accepted \[kg m²\].
pub const MAX_INERTIA: f64 = 1e12;
/// Largest absolute gravity component accepted by [`crate::Model::set_gravity`] \[m/s²\].
pub const MAX_GRAVITY: f64 = 1e4;
/// Smallest factor accepted by [`crate::Model::with_inertia_scale`].
pub const MIN_INERTIA_SCALE: f64 = 1e-6;
/// Largest factor accepted by [`crate::Model::with_inertia_scale`].
pub const MAX_INERTIA_SCALE: f64 = 1e6;
/// Tolerance on `max |RᵀR − I|` and `|det R − 1|` for rotations given by the user.
pub const ROTATION_TOL: f64 = 1e-9;
/// Largest nv accepted by [`crate::Workspace::try_new`] (the dense n × n buffers of M, C, L,
/// M⁻¹ and the 6 × n blocks of the M⁻¹ recursion take about 80 · nv² bytes: 320 MB at 2,000).
pub const MAX_DENSE_NV: usize = 2000;
