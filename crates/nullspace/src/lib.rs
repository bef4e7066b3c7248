//! # nullspace — dynamically consistent projectors and the extended Jacobian
//!
//! The decoupling half of Iskandar, Ott, Albu-Schäffer, Siciliano, Dietrich, *Hybrid
//! Force-Impedance Control for Fast End-Effector Motions*, IEEE RA-L 2023: the stacked Jacobian
//! J̄ = [J_Φ; J_x; J_v] (eq. 9), its inverse A (eq. 10), the constrained-system matrices M̄ and
//! C̄ (eq. 11), Λ_Φ (eq. 14); and, on their own, the dynamically consistent projectors of
//! Dietrich, Ott, Albu-Schäffer (IJRR 2015) for redundant torque-controlled arms.
//!
//! Flow: M, M⁻¹, C from any dynamics library (e.g. the `rbd` crate's `crba`,
//! `cholesky::mass_matrix_inverse` and `coriolis_matrix`; this crate does not depend on it)
//! and the task Jacobians → [`ExtendedJacobian::update`] (or [`TaskProjector::update`]) →
//! views of the results. Preallocated, no allocation per call; dense kernels are faer's,
//! behind [`dense`] (SVD, SPD and LU inverses) and [`kernels`] (the products `dst = a b`,
//! `a bᵀ`, `aᵀ b` and their accumulating forms, public for the laws and the simulator).
//!
//! ## Notation
//! | paper | meaning | Rust |
//! |---|---|---|
//! | J̄ (9) | [J_Φ; J_x; J_v] | [`ExtendedJacobian::j_bar`] |
//! | J_v = J₂N (fn. 5) | null-space velocity Jacobian | [`ExtendedJacobian::j_v`] |
//! | A = J̄⁻¹ (10) | inverse, free columns A S | [`ExtendedJacobian::a_mat`], [`ExtendedJacobian::a_free`] |
//! | M̄, C̄ (11) | constrained-system inertia / Coriolis | [`ExtendedJacobian::m_bar_free`], [`ExtendedJacobian::c_bar_free`] |
//! | M_x, C_x (16) | free-direction blocks | [`ExtendedJacobian::m_x`], [`ExtendedJacobian::c_x`] |
//! | Λ_Φ (14) | (J_Φ M⁻¹ J_Φᵀ)⁻¹ | [`ExtendedJacobian::lambda_phi`] |
//! | Λ | operational-space inertia | [`TaskProjector::lambda`] |
//! | J^{M+} | M⁻¹JᵀΛ | [`TaskProjector::dyn_consistent_inverse`] |
//! | N, Nᵀ | velocity / torque null-space projectors | [`TaskProjector::null_space_velocity`], [`TaskProjector::null_space_torque`] |

// The README's example compiles and runs as a doctest of this crate.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

// The linear-algebra crate of the API, at the version the types are built with.
pub use nalgebra;

pub mod conditioning;
pub mod dense;
pub mod error;
pub mod extended;
pub mod kernels;
pub mod projector;

pub use error::{NullspaceError, Result};
pub use extended::{ExtendedJacobian, TaskJacobians, joint_selection};
pub use projector::{PriorityProjectors, TaskProjector, static_projector};
