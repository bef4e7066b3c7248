//! The plane: φ(p) = nᵀ(p − p₀), on parry's `HalfSpace`.

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::HalfSpace;
use rbd::Se3;

use crate::error::{Result, finite3};
use crate::geom;
use crate::surface::{Surface, SurfacePoint, to_world};

/// An infinite plane: the local xy-plane of `pose`, outward normal local +z. Coordinates
/// (u, v) are the local x and y \[m\]; ∇²φ = 0.
#[derive(Clone, Debug)]
pub struct Plane {
    pose: Se3,
    shape: HalfSpace,
}

impl Plane {
    /// The plane z = 0 of the frame `pose` (placement of the plane frame in world).
    pub fn new(pose: Se3) -> Self {
        Self { pose, shape: HalfSpace::new(geom::to_parry(&Vector3::z())) }
    }

    /// The plane through `point` with outward normal `normal` (normalised here), u along the
    /// projection of world x onto the plane (world y if the normal is along x).
    pub fn from_point_normal(point: Vector3<f64>, normal: Vector3<f64>) -> Result<Self> {
        finite3("plane point", &point)?;
        finite3("plane normal", &normal)?;
        let nn = normal.norm();
        if nn < 1e-12 {
            return Err(crate::ConstraintError::InvalidGeometry {
                surface: "plane",
                what: "zero normal".into(),
            });
        }
        let z = normal / nn;
        let seed = if z.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let x = (seed - z * z.dot(&seed)).normalize();
        let y = z.cross(&x);
        Ok(Self::new(Se3::new(Matrix3::from_columns(&[x, y, z]), point)))
    }

    /// Placement of the plane frame in world.
    pub fn pose(&self) -> &Se3 {
        &self.pose
    }
}

impl Surface for Plane {
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
        finite3("p", p)?;
        // local point; signed distance from parry's half-space (negative inside)
        let pl = self.pose.rotation.transpose() * (p - self.pose.translation);
        let proj = self.shape.project_local_point(geom::to_parry(&pl), false);
        let c = geom::from_parry(proj.point);
        *out = SurfacePoint {
            phi: pl.z,
            closest: c,
            normal: Vector3::z(),
            hessian: Matrix3::zeros(),
            tangent_u: Vector3::x(),
            tangent_v: Vector3::y(),
            uv: Vector2::new(pl.x, pl.y),
            duv_dp: Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0),
            d2uv_dp2: [Matrix3::zeros(); 2],
            frame_rate: Matrix3::zeros(),
        };
        to_world(out, &self.pose.rotation, &self.pose.translation);
        Ok(())
    }

    fn coordinate_scale(&self) -> [f64; 2] {
        [1.0, 1.0]
    }

    fn kind(&self) -> &'static str {
        "plane"
    }

    fn point_at(&self, uv: &Vector2<f64>) -> Result<Vector3<f64>> {
        Ok(self.pose.transform_point(&Vector3::new(uv.x, uv.y, 0.0)))
    }
}
