//! # rbd — rigid-body dynamics for fixed-base kinematic trees
//!
//! A Pinocchio-like library in pure Rust: an immutable [`Model`] loaded from URDF, a
//! preallocated [`Workspace`] (Pinocchio's Data), and one function per algorithm that writes
//! into the workspace and returns a view of its result. After `Workspace::new` nothing
//! allocates, so the calls fit a 1 kHz control loop (a counting-allocator test proves it).
//!
//! ```
//! use nalgebra::DVector;
//! use rbd::{Model, Workspace};
//!
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="2"/>
//!     <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
//!   <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/>
//!     <axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf)?;
//! let mut ws = Workspace::new(&model);
//! let q = DVector::from_element(1, 0.3);
//! let qd = DVector::from_element(1, 1.0);
//! let qdd = DVector::zeros(1);
//! let tau = rbd::rnea(&model, &mut ws, &q, &qd, &qdd)?.clone();
//! let m = rbd::crba(&model, &mut ws, &q)?;
//! assert!((m[(0, 0)] - (0.01 + 2.0 * 0.25)).abs() < 1e-12);
//! let g = rbd::generalized_gravity(&model, &mut ws, &q)?;
//! assert!((tau[0] - g[0]).abs() < 1e-12); // a single hinge has no Coriolis torque
//! # Ok::<(), rbd::RbdError>(())
//! ```
//!
//! ## Conventions
//! - SI units; world z up; gravity (0, 0, −9.81) m/s² unless [`Model::set_gravity`] says otherwise.
//! - Joint order: movable joints depth first from the root in URDF order ([`Model::joint_names`]);
//!   nq = nv (revolute, continuous and prismatic joints have one coordinate each; a continuous
//!   joint's coordinate is its angle, unlike Pinocchio's (cos, sin) pair).
//! - Spatial vectors are [linear; angular] (Pinocchio's order). Frame Jacobians are 6 × nv in
//!   world axes at the frame origin (Pinocchio's LOCAL_WORLD_ALIGNED); the body-frame variant is
//!   [`frame_jacobian_local`].
//! - M is full and symmetric. C is the Christoffel-consistent Coriolis matrix: Ṁ = C + Cᵀ.
//! - A joint armature a ([`Model::with_armature`], zeros by default) enters as in Pinocchio:
//!   M = CRBA + diag(a), RNEA τ += a ∘ q̈, ABA and M⁻¹ with D_i += a_i, T += ½ Σ a_i q̇_i²;
//!   C and g are unchanged.
//! - Gravity enters RNEA and ABA as a base acceleration −g; `τ = M q̈ + C q̇ + g(q)`.
//!
//! ## Model and parsing
//! [`model`] holds the immutable description ([`Model`], [`Body`], [`Joint`], [`Frame`], the load
//! options and warnings) and knows no file format; [`urdf`] parses URDF text into a validated
//! tree description and builds the model from it (as Pinocchio keeps `parsers/` apart from
//! `multibody/`).
//!
//! ## Algorithms (one module each)
//! | module | functions | source |
//! |---|---|---|
//! | [`kinematics`] | [`forward_kinematics`], [`forward_kinematics_bodies`] (joints only), [`frame_placement`], [`frame_velocity`] | RBDA §4.4 |
//! | [`jacobian`] | [`frame_jacobian`], [`frame_jacobian_local`], [`frame_jacobian_dot`], [`frame_jdot_qd`], [`frame_motion`] | RBDA §4.7 |
//! | [`mod@rnea`] | [`rnea()`], [`rnea_with_external_forces`], [`generalized_gravity`], [`nonlinear_effects`] | RBDA §5.3, Table 5.1 |
//! | [`mod@crba`] | [`crba()`] | RBDA §6.2, Table 6.2 |
//! | [`coriolis`] | [`coriolis_matrix`] | Echeandia & Wensing 2021 |
//! | [`mod@aba`] | [`aba()`], [`mass_matrix_inverse`] (O(n²) articulated-body recursion) | RBDA §7.3, Table 7.1; Carpentier & Mansard 2018 |
//! | [`cholesky`] | [`cholesky::factor`], [`cholesky::solve`], [`cholesky::forward_dynamics`], [`cholesky::mass_matrix_inverse`] | RBDA §6.5, Table 6.3 |
//! | [`energy`] | [`kinetic_energy`], [`potential_energy`] | RBDA §2.13 |
//! | [`terms`] | [`compute_all_terms`] (one pass each way: M, C q̇ + g, g, world axes, twists), then [`compute_coriolis`], [`get_frame_placement`], [`get_frame_jacobian`], [`get_frame_motion`], [`get_mass_matrix_inverse`] | Pinocchio's `computeAllTerms` |
//!
//! RBDA = R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008.
//!
//! ## Features
//! - `conformance` (off by default): the module `rbd::conformance`, the JSON format of the
//!   cross-check against Pinocchio (read oracle files, evaluate every quantity, compare); it adds
//!   `serde_json`. `hfic-repro` turns it on.
//!
//! ## Errors
//! Every entry point returns [`Result`]: wrong vector lengths, non-finite inputs, unknown frames,
//! a workspace of another model, and every URDF problem are typed [`RbdError`]s. The bounds that
//! make this hold for any input (URDF size and nesting, physical ranges of model parameters,
//! workspace size) are listed in [`limits`]; finite inputs whose results overflow (e.g.
//! q̇ ~ 1e155) are [`RbdError::Overflow`], never `Ok` with NaN.

// The README's example compiles and runs as a doctest of this crate.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

// The linear-algebra crate of the API (DVector, DMatrix, Vector3, …), at the version the types
// are built with.
pub use nalgebra;

pub mod aba;
mod build;
mod check;
pub mod cholesky;
#[cfg(feature = "conformance")]
pub mod conformance;
pub mod coriolis;
pub mod crba;
pub mod energy;
pub mod error;
mod gravity;
pub mod jacobian;
pub mod kinematics;
pub mod limits;
pub mod model;
pub mod rnea;
pub mod spatial;
pub mod terms;
pub mod urdf;
mod validate;
pub mod workspace;

pub use aba::{aba, mass_matrix_inverse};
pub use coriolis::coriolis_matrix;
pub use crba::crba;
pub use energy::{kinetic_energy, potential_energy};
pub use error::{Num, RbdError, Result};
pub use jacobian::{
    FrameMotion, frame_jacobian, frame_jacobian_dot, frame_jacobian_local, frame_jdot_qd, frame_motion,
};
pub use kinematics::{forward_kinematics, forward_kinematics_bodies, frame_placement, frame_velocity};
pub use model::{
    Body, Frame, FrameId, FrameKind, Joint, JointKind, JointLimits, LoadOptions, Model, ModelWarning,
};
pub use rnea::{generalized_gravity, nonlinear_effects, rnea, rnea_with_external_forces};
pub use spatial::{Force, Inertia, Motion, Se3};
pub use terms::{
    compute_all_terms, compute_coriolis, get_frame_jacobian, get_frame_motion, get_frame_placement,
    get_mass_matrix_inverse,
};
pub use workspace::Workspace;

/// A model behind an [`std::sync::Arc`] from a borrowed one (a deep copy): lets the crates that
/// keep a shared model (`control::ContactTask`, `lwr_sim::Simulator`, the bindings) take
/// either `&Model` (copied once) or an `Arc<Model>` (shared, never copied), as Pinocchio's
/// `Data` refers to a `Model` it does not own.
impl From<&Model> for std::sync::Arc<Model> {
    fn from(model: &Model) -> Self {
        std::sync::Arc::new(model.clone())
    }
}
