//! # constraints — surface contact constraints for hybrid force-impedance control
//!
//! The geometric half of Iskandar, Ott, Albu-Schäffer, Siciliano, Dietrich, *Hybrid
//! Force-Impedance Control for Fast End-Effector Motions*, IEEE RA-L 2023, Sec. III: a tool
//! point pressed on a surface gives the constraint Φ(q) = φ(p(q)) (eq. 7), its Jacobian J_Φ
//! (eq. 8), the derivative term J̇_Φ q̇ (eq. 13) that the conventional force laws leave out, and
//! the free coordinates x on the surface with J_x and J̇_x q̇.
//!
//! Flow: a [`Surface`] (plane, cylinder, sphere, triangle mesh — in code or from an OBJ/STL
//! file with [`Mesh::from_file`]; parry3d-f64 geometry behind [`geom`]) + a tool frame of an [`rbd::Model`] → [`ContactConstraint`] →
//! [`ConstraintWorkspace::new`] → [`ContactConstraint::update`] at each control tick (no
//! allocation).
//!
//! ## Notation
//! | paper | meaning | Rust |
//! |---|---|---|
//! | Φ(q) (7) | constraint: signed distance of the tool point | [`ConstraintWorkspace::phi`] |
//! | J_Φ (8) | constraint Jacobian nᵀJ_p (c × n) | [`ConstraintWorkspace::j_phi`] |
//! | J̇_Φ q̇ (13) | nᵀJ̇_pq̇ + ṗᵀ∇²φṗ | [`ConstraintWorkspace::j_phi_dot_qd`] |
//! | J̇_Φ | derivative of J_Φ (for Ȧ, eq. 11) | [`ConstraintWorkspace::j_phi_dot`] |
//! | x, J_x (9) | free coordinates (2 tangential + 3 rotational) and Jacobian | [`ConstraintWorkspace::x_tangential`], [`ConstraintWorkspace::j_x`] |
//! | J̇_x q̇ | derivative term of the free coordinates | [`ConstraintWorkspace::j_x_dot_qd`] |
//! | n, ∇²φ | outward normal, Hessian (shape operator) | [`SurfacePoint::normal`], [`SurfacePoint::hessian`] |
//! | β, x (Exp. 4) | cylinder coordinates (angle, axial) | [`SurfacePoint::uv`] on a [`Cylinder`] |
//! | c, m − c | constrained / free task dimensions | [`C_POINT`] = 1, [`M_FREE_POINT`] = 5 |
//!
//! Conventions: φ > 0 outside; n = ∇φ outward; Jacobian rows in world axes (rbd's
//! LOCAL_WORLD_ALIGNED); the free coordinates are lengths (the surface's
//! [`Surface::coordinate_scale`] turns angles into arc lengths), so stiffnesses are in N/m.

// The README's example compiles and runs as a doctest of this crate.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

// The crates of the API (models and workspaces from rbd, vectors from nalgebra), at the
// versions the types are built with.
pub use nalgebra;
pub use rbd;

pub mod any;
pub mod contact;
pub mod cylinder;
pub mod error;
pub mod geom;
pub mod mesh;
pub mod orientation;
pub mod plane;
pub mod sphere;
pub mod surface;

pub use any::AnySurface;
pub use contact::{C_POINT, ConstraintWorkspace, ContactConstraint, M_FREE_POINT};
pub use cylinder::Cylinder;
pub use error::{ConstraintError, Result};
pub use mesh::Mesh;
pub use orientation::{desired_tool_rotation, orientation_error};
pub use plane::Plane;
pub use sphere::Sphere;
pub use surface::{Surface, SurfacePoint};

/// Forwarding for the owned and shared pointers a holder keeps a surface in.
macro_rules! forward_surface {
    ($($ptr:ident)::+) => {
        impl<S: Surface + ?Sized> Surface for $($ptr)::+<S> {
            fn query(&self, p: &nalgebra::Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
                (**self).query(p, out)
            }
            fn coordinate_scale(&self) -> [f64; 2] {
                (**self).coordinate_scale()
            }
            fn kind(&self) -> &'static str {
                (**self).kind()
            }
            fn point_at(&self, uv: &nalgebra::Vector2<f64>) -> Result<nalgebra::Vector3<f64>> {
                (**self).point_at(uv)
            }
        }
    };
}
forward_surface!(Box);
forward_surface!(std::sync::Arc);
