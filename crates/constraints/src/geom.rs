//! The one adapter between nalgebra (this workspace) and parry3d-f64's glam types.
//!
//! parry ≥ 0.26 speaks glam (`DVec3`, `DPose3`); everything else here is nalgebra. All
//! conversions go through this module, which also records parry's shape conventions:
//! - `Cylinder` is centred at the local origin with its axis along local **+Y** and extends over
//!   `[-half_height, half_height]` (URDF cylinders run along Z: rotate by 90° about X);
//! - `HalfSpace` is the plane through the local origin with the given outward normal, which
//!   parry does **not** normalise;
//! - `Ball` is centred at the local origin;
//! - `TriMesh` needs `TriMeshFlags::ORIENTED` for meaningful inside/outside tests.
//!
//! Queries are made in the shape's local frame (`project_local_point`), so poses never cross
//! the boundary: each surface keeps its world pose as an [`rbd::Se3`].

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Mat3, Vector as PVec};

/// nalgebra → parry vector.
#[inline]
pub fn to_parry(v: &Vector3<f64>) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

/// parry → nalgebra vector.
#[inline]
pub fn from_parry(v: PVec) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// parry → nalgebra 3×3 matrix (glam is column-major).
#[inline]
pub fn mat_from_parry(m: &Mat3) -> Matrix3<f64> {
    Matrix3::from_columns(&[from_parry(m.x_axis), from_parry(m.y_axis), from_parry(m.z_axis)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roundtrip() {
        let v = Vector3::new(1.0, -2.0, 3.5);
        assert_eq!(from_parry(to_parry(&v)), v);
        let m = Mat3::from_cols(PVec::new(1.0, 2.0, 3.0), PVec::new(4.0, 5.0, 6.0), PVec::new(7.0, 8.0, 9.0));
        let n = mat_from_parry(&m);
        assert_eq!(n[(0, 1)], 4.0);
        assert_eq!(n[(2, 0)], 3.0);
    }
}
