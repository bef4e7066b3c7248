//! The sphere: φ(p) = ρ − r with ρ = |p − centre|, on parry's `Ball`.
//!
//! Coordinates: azimuth λ = atan2(y, x) about local +z and elevation θ = asin(z/ρ) \[rad\];
//! tangent frame (e_λ, e_θ, n) (east, north, up), right-handed. With r_xy = ρ cos θ and
//! e_xy = (cos λ, sin λ, 0):
//! - ∇φ = n, ∇²φ = (I − nnᵀ)/ρ;
//! - ∇λ = e_λ/r_xy, ∇²λ = −(e_xy e_λᵀ + e_λ e_xyᵀ)/r_xy²;
//! - ∇θ = e_θ/ρ, ∇²θ = −(n e_θᵀ + e_θ nᵀ)/ρ² − tan θ e_λ e_λᵀ/ρ²;
//! - the frame turns with ω = z λ̇ − e_λ θ̇, so W = z ∇λᵀ − e_λ ∇θᵀ.
//!
//! The coordinates are singular at the poles (|θ| → 90°): a typed error below
//! [`POLE_TOL`] of cos θ.

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Ball;
use rbd::Se3;

use crate::error::{ConstraintError, Result, finite3};
use crate::geom;
use crate::surface::{Surface, SurfacePoint, to_world};

/// cos θ below which the pole is too close for the (λ, θ) chart.
pub const POLE_TOL: f64 = 1e-6;

/// A sphere of radius r centred at the origin of `pose`.
#[derive(Clone, Debug)]
pub struct Sphere {
    pose: Se3,
    shape: Ball,
    max_distance: f64,
}

impl Sphere {
    /// Radius `radius` \[m\], centred at the origin of `pose` (whose z axis is the polar axis).
    pub fn new(radius: f64, pose: Se3) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(ConstraintError::InvalidGeometry {
                surface: "sphere",
                what: format!("radius {radius} must be positive"),
            });
        }
        finite3("sphere pose translation", &pose.translation)?;
        Ok(Self { pose, shape: Ball::new(radius), max_distance: f64::INFINITY })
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

    /// Placement of the sphere frame (origin = centre, z = polar axis) in world.
    pub fn pose(&self) -> &Se3 {
        &self.pose
    }
}

impl Surface for Sphere {
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
        finite3("p", p)?;
        let pl = self.pose.rotation.transpose() * (p - self.pose.translation);
        let r = self.shape.radius;
        let rho = pl.norm();
        if rho < 1e-9 {
            return Err(ConstraintError::NormalUndefined {
                surface: "sphere",
                feature: "centre",
                distance: rho,
            });
        }
        let r_xy = (pl.x * pl.x + pl.y * pl.y).sqrt();
        if r_xy < POLE_TOL * rho {
            return Err(ConstraintError::CoordinateSingular {
                surface: "sphere",
                feature: "pole",
                distance: r_xy,
            });
        }
        // closest point from parry (the projection onto the ball's boundary)
        let c = geom::from_parry(self.shape.project_local_point(geom::to_parry(&pl), false).point);
        let phi = rho - r;
        if phi.abs() > self.max_distance {
            return Err(ConstraintError::TooFar {
                surface: "sphere",
                distance: phi.abs(),
                max: self.max_distance,
            });
        }
        let n = pl / rho;
        let (lam, th) = (pl.y.atan2(pl.x), (pl.z / rho).clamp(-1.0, 1.0).asin());
        let e_xy = Vector3::new(lam.cos(), lam.sin(), 0.0);
        let e_lam = Vector3::new(-lam.sin(), lam.cos(), 0.0);
        let e_th = n.cross(&e_lam);
        let g_lam = e_lam / r_xy;
        let g_th = e_th / rho;
        let h_lam = -(e_xy * e_lam.transpose() + e_lam * e_xy.transpose()) / (r_xy * r_xy);
        let h_th = -(n * e_th.transpose() + e_th * n.transpose()) / (rho * rho)
            - th.tan() * e_lam * e_lam.transpose() / (rho * rho);
        *out = SurfacePoint {
            phi,
            closest: c,
            normal: n,
            hessian: (Matrix3::identity() - n * n.transpose()) / rho,
            tangent_u: e_lam,
            tangent_v: e_th,
            uv: Vector2::new(lam, th),
            duv_dp: Matrix2x3::new(g_lam.x, g_lam.y, g_lam.z, g_th.x, g_th.y, g_th.z),
            d2uv_dp2: [h_lam, h_th],
            frame_rate: Vector3::z() * g_lam.transpose() - e_lam * g_th.transpose(),
        };
        to_world(out, &self.pose.rotation, &self.pose.translation);
        Ok(())
    }

    fn coordinate_scale(&self) -> [f64; 2] {
        [self.shape.radius, self.shape.radius]
    }

    fn kind(&self) -> &'static str {
        "sphere"
    }

    fn point_at(&self, uv: &Vector2<f64>) -> Result<Vector3<f64>> {
        let (lam, th) = (uv.x, uv.y);
        let n = Vector3::new(th.cos() * lam.cos(), th.cos() * lam.sin(), th.sin());
        Ok(self.pose.transform_point(&(n * self.shape.radius)))
    }
}
