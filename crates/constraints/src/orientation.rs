//! Orientation error for the rotational impedance: the quaternion (axis-angle) error of
//! Caccavale, Natale, Siciliano, Villani, "Six-DOF impedance control based on angle/axis
//! representations", IEEE T-RA 15(2), 1999 (reference \[24\] of Iskandar et al., RA-L 2023).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Orientation error `e_o = 2 sgn(η) ε` of the unit quaternion (η, ε) of `R R_desᵀ`, in world
/// axes: `e_o = 2 sin(θ/2) k` for a rotation by θ about k from the desired to the actual
/// orientation (the shorter way), so `e_o ≈ θ k` for small errors. The elastic torque of a
/// rotational stiffness K_o is `−K_o e_o` (Caccavale et al. 1999).
pub fn orientation_error(r: &Matrix3<f64>, r_des: &Matrix3<f64>) -> Vector3<f64> {
    let rel = Rotation3::from_matrix_unchecked(r * r_des.transpose());
    let quat = UnitQuaternion::from_rotation_matrix(&rel);
    let (w, v) = (quat.w, quat.imag());
    if w < 0.0 { -2.0 * v } else { 2.0 * v }
}

/// The desired tool orientation that follows the surface: tool z axis against the outward
/// normal (pressing into the surface), tool x axis at angle `yaw` from `tangent_u` towards
/// `tangent_v`: columns `(x_d, y_d, z_d)` with `z_d = −n`, `x_d = cos ψ t_u + sin ψ t_v`,
/// `y_d = z_d × x_d`.
pub fn desired_tool_rotation(
    normal: &Vector3<f64>,
    tangent_u: &Vector3<f64>,
    tangent_v: &Vector3<f64>,
    yaw: f64,
) -> Matrix3<f64> {
    let (s, c) = yaw.sin_cos();
    let z = -normal;
    let x = tangent_u * c + tangent_v * s;
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn error_is_the_rotation_vector_for_small_angles() {
        let r_des = *Rotation3::from_euler_angles(0.3, -0.2, 1.0).matrix();
        let k = Vector3::new(1.0, 2.0, -0.5).normalize();
        for th in [1e-4, 0.1, 1.0, 3.0] {
            let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(k), th).matrix() * r_des;
            let e = orientation_error(&r, &r_des);
            assert_relative_eq!(e, k * 2.0 * (th / 2.0).sin(), epsilon = 1e-12);
        }
        assert_eq!(orientation_error(&r_des, &r_des), Vector3::zeros());
    }

    #[test]
    fn desired_rotation_is_proper() {
        let n = Vector3::new(0.0, 0.6, 0.8);
        let tu = Vector3::x();
        let tv = n.cross(&tu);
        let r = desired_tool_rotation(&n, &tu, &tv, 0.4);
        assert_relative_eq!(r.transpose() * r, Matrix3::identity(), epsilon = 1e-12);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-12);
        assert_relative_eq!(r.column(2).into_owned(), -n, epsilon = 1e-12);
    }
}
