//! The cylinder (Experiments 3–4): φ(p) = ρ − r with ρ the distance from the axis, on parry's
//! `Cylinder` (axis along local +Y).
//!
//! With a the axis, e_ρ = n the radial unit vector and e_β = a × e_ρ (ARCHITECTURE.md):
//! - ∇φ = e_ρ, ∇²φ = (I − aaᵀ − nnᵀ)/ρ = e_β e_βᵀ/ρ (curvature 1/r on the surface);
//! - coordinates (β, s): β = atan2(−z, x) the angle about +Y from local +X \[rad\], s = y the
//!   axial position \[m\] (the paper's (β, x) of Experiment 4);
//! - ∇β = e_β/ρ, ∇²β = −(e_ρ e_βᵀ + e_β e_ρᵀ)/ρ², ∇s = a, ∇²s = 0;
//! - tangent frame (e_β, a, e_ρ), right-handed, turning about a at β̇: W = a e_βᵀ/ρ.

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Cylinder as PCylinder;
use rbd::Se3;

use crate::error::{ConstraintError, Result, finite3};
use crate::geom;
use crate::surface::{Surface, SurfacePoint, to_world};

/// Below this distance from the axis the normal is undefined \[m\].
const AXIS_TOL: f64 = 1e-9;

/// A circular cylinder of radius r, axis the local +Y of `pose`, lateral surface over
/// `|y| ≤ half_height` (use `f64::INFINITY` for an unbounded one).
#[derive(Clone, Debug)]
pub struct Cylinder {
    pose: Se3,
    shape: PCylinder,
    max_distance: f64,
}

impl Cylinder {
    /// Radius `radius` \[m\], axial extent `±half_height` \[m\] about the origin of `pose`.
    pub fn new(radius: f64, half_height: f64, pose: Se3) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) || half_height.is_nan() || half_height <= 0.0 {
            return Err(ConstraintError::InvalidGeometry {
                surface: "cylinder",
                what: format!("radius {radius} and half height {half_height} must be positive"),
            });
        }
        finite3("cylinder pose translation", &pose.translation)?;
        Ok(Self { pose, shape: PCylinder::new(half_height, radius), max_distance: f64::INFINITY })
    }

    /// Reject query points farther than `d` from the surface with [`ConstraintError::TooFar`].
    pub fn with_max_distance(mut self, d: f64) -> Self {
        self.max_distance = d;
        self
    }

    /// Radius \[m\].
    pub fn radius(&self) -> f64 {
        self.shape.radius
    }

    /// Half the axial extent of the lateral surface \[m\] (may be `f64::INFINITY`).
    pub fn half_height(&self) -> f64 {
        self.shape.half_height
    }

    /// Placement of the cylinder frame (axis = local +Y) in world.
    pub fn pose(&self) -> &Se3 {
        &self.pose
    }

    /// World point on the surface at coordinates (β, s), with its outward normal.
    pub fn point_at(&self, beta: f64, s: f64) -> (Vector3<f64>, Vector3<f64>) {
        let r = self.shape.radius;
        let e_rho = Vector3::new(beta.cos(), 0.0, -beta.sin());
        let pl = e_rho * r + Vector3::y() * s;
        (self.pose.transform_point(&pl), self.pose.rotation * e_rho)
    }
}

impl Surface for Cylinder {
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
        finite3("p", p)?;
        let pl = self.pose.rotation.transpose() * (p - self.pose.translation);
        let r = self.shape.radius;
        // radial direction and distance from the axis
        let rho = (pl.x * pl.x + pl.z * pl.z).sqrt();
        if rho < AXIS_TOL {
            return Err(ConstraintError::NormalUndefined {
                surface: "cylinder",
                feature: "axis",
                distance: rho,
            });
        }
        if pl.y.abs() > self.shape.half_height {
            // distance to the finite cylinder (parry), for the message
            let d = self.shape.distance_to_local_point(geom::to_parry(&pl), false);
            return Err(ConstraintError::OutsideSurface {
                surface: "cylinder",
                what: format!(
                    "axial position {:.4} m beyond ±{} m; distance to the cylinder {:.4} m",
                    pl.y, self.shape.half_height, d
                ),
            });
        }
        let phi = rho - r;
        if phi.abs() > self.max_distance {
            return Err(ConstraintError::TooFar {
                surface: "cylinder",
                distance: phi.abs(),
                max: self.max_distance,
            });
        }
        let a = Vector3::y();
        let n = Vector3::new(pl.x / rho, 0.0, pl.z / rho);
        let e_beta = a.cross(&n);
        let beta = (-pl.z).atan2(pl.x);
        let h_beta = -(n * e_beta.transpose() + e_beta * n.transpose()) / (rho * rho);
        let gb = e_beta / rho;
        *out = SurfacePoint {
            phi,
            closest: Vector3::new(n.x * r, pl.y, n.z * r),
            normal: n,
            hessian: e_beta * e_beta.transpose() / rho,
            tangent_u: e_beta,
            tangent_v: a,
            uv: Vector2::new(beta, pl.y),
            duv_dp: Matrix2x3::new(gb.x, gb.y, gb.z, a.x, a.y, a.z),
            d2uv_dp2: [h_beta, Matrix3::zeros()],
            frame_rate: a * gb.transpose(),
        };
        to_world(out, &self.pose.rotation, &self.pose.translation);
        Ok(())
    }

    fn coordinate_scale(&self) -> [f64; 2] {
        [self.shape.radius, 1.0]
    }

    fn kind(&self) -> &'static str {
        "cylinder"
    }

    fn point_at(&self, uv: &Vector2<f64>) -> Result<Vector3<f64>> {
        Ok(self.point_at(uv.x, uv.y).0)
    }
}
