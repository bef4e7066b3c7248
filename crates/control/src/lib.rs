//! # control — impedance, conventional force and hybrid force-impedance laws
//!
//! The laws of Iskandar, Ott, Albu-Schäffer, Siciliano, Dietrich, *Hybrid Force-Impedance
//! Control for Fast End-Effector Motions*, IEEE RA-L 2023, as allocation-free [`Controller`]s
//! for 1 kHz loops:
//! - [`ImpedanceController`]: Cartesian impedance, eq. 3–4, with modal damping (footnote 6) and
//!   a dynamically consistent null-space joint impedance;
//! - [`ConventionalController`]: the conventional force law, eq. 5–6 (impedance in the free
//!   directions, feed-forward force plus PID along the normal);
//! - [`HybridController`]: the proposed law, eq. 14–19 with the optional PI of eq. 20 and the
//!   q̇ = 0 ablation of Simulation #1;
//! - [`Activated`]: smooth activation from free-space impedance to a force law and back.
//!
//! Each law owns a [`ContactTask`] (model, tool frame, surface, null-space joints) and takes
//! [`gains`] in physical units (presets from Table I), a tangential [`mod@reference`] on the
//! surface and a force profile F_des(t).
//!
//! ```
//! use constraints::Plane;
//! use control::{ContactTask, Controller, ControlInput, HybridController, HybridOptions, ImpedanceGains};
//! use control::reference::{ForceProfile, Path, SurfaceTrajectory, TimeScaling};
//! use nalgebra::{DVector, Vector3};
//!
//! let model = rbd::Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/lwr4plus.urdf"))?;
//! let table = Plane::from_point_normal(Vector3::new(0.55, 0.0, 0.30), Vector3::z())?;
//! let task = ContactTask::new(&model, "lwr_tool_tip", Box::new(table), &[2])?; // null space: E1
//! let circle = SurfaceTrajectory {
//!     path: Path::Circle { center: [0.55, 0.0], radius: 0.05, phase: 0.0 },
//!     timing: TimeScaling::Cruise { t0: 0.0, ramp: 0.5, rate: 2.0 * std::f64::consts::PI },
//! };
//! let mut law = HybridController::new(task, ImpedanceGains::paper_simulation(), circle,
//!     ForceProfile::constant(10.0), HybridOptions::default())?;
//! let (q, qd) = (DVector::from_vec(vec![0.0, 0.6, 0.0, -1.4, 0.0, 1.1, 0.0]), DVector::zeros(7));
//! let mut tau = DVector::zeros(7);
//! law.step(&ControlInput::new(0.0, &q, &qd), &mut tau)?;
//! assert!(tau.iter().all(|t| t.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Notation
//! | paper | meaning | Rust |
//! |---|---|---|
//! | F_Φ^ctrl (19) | control force along the constraint | [`Diagnostics::f_phi_ctrl`] |
//! | F_ẋ^ctrl (16) | control force in the free directions | [`HybridController::f_x_ctrl`] |
//! | F_v^ctrl (fn. 5) | null-space force | internal, −k(q_v − q_v,d) − d v |
//! | K_ẋ, D_ẋ | stiffness, modal damping | [`ImpedanceGains`], [`damping::modal_damping5`] |
//! | k_P, k_I (20) | force feedback gains | [`ForceGains`] |
//! | F_des(t) | desired force | [`reference::ForceProfile`] |
//! | x_des(t) | desired free coordinates | [`reference::SurfaceTrajectory`] |

// One dependency is enough: the crates of the API, at the versions the types are built with.
pub use constraints;
pub use nalgebra;
pub use nullspace;
pub use rbd;

pub mod activation;
pub mod controller;
pub mod damping;
pub mod error;
pub mod force_pi;
pub mod gains;
pub mod hybrid;
pub mod impedance;
pub mod law;
pub mod reference;
pub mod task;

pub use activation::{Activated, ActivationConfig};
pub use controller::{ControlInput, Controller, Diagnostics, ForceTerms};
pub use damping::ModalDamping;
pub use error::{ControlError, Result};
pub use force_pi::{ConventionalController, ConventionalLaw};
pub use gains::{ForceGains, ImpedanceGains};
pub use hybrid::{HybridController, HybridLaw, HybridOptions};
pub use impedance::{ImpedanceController, ImpedanceLaw};
pub use law::{ContactLaw, TaskController};
pub use task::ContactTask;
