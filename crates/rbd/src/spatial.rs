//! Spatial algebra: rigid transforms, motion and force vectors, spatial inertias.
//!
//! Conventions (Pinocchio's, stated once here and used by every algorithm):
//! - 6-vectors are ordered **[linear; angular]**: a [`Motion`] is (v, ω), a [`Force`] is (f, n).
//! - An [`Se3`] `x_ab` is the placement of frame b in frame a: `p_a = R p_b + t`. Its
//!   [`act_motion`](Se3::act_motion) maps b-coordinates to a-coordinates, `inv_act_*` the reverse.
//! - A spatial [`Inertia`] is stored as (m, h = m·c, I_o): mass, first moment of mass and
//!   rotational inertia about the frame origin, so that sums and changes of frame are linear.
//!
//! These are the operators of RBDA (Featherstone 2008) Ch. 2, written in Pinocchio's
//! [linear; angular] order: Featherstone's motion transform X and force transform X* = X⁻ᵀ,
//! the cross products v× and v×* (RBDA eq. 2.31–2.32) and the spatial inertia (RBDA eq. 2.62–2.63).

use nalgebra::{Isometry3, Matrix3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};

/// Skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A rigid transform (rotation matrix + translation).
///
/// `x_ab` is the placement of frame b in frame a: a point with b-coordinates `p_b` has
/// a-coordinates `R p_b + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// Rotation from b-axes to a-axes.
    pub rotation: Matrix3<f64>,
    /// Origin of b expressed in a.
    pub translation: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// From a rotation matrix and a translation.
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self { rotation, translation }
    }

    /// URDF `<origin xyz rpy>`: R = Rz(yaw) Ry(pitch) Rx(roll), fixed-axis roll-pitch-yaw.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let r = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self { rotation: *r.to_rotation_matrix().matrix(), translation: Vector3::from(xyz) }
    }

    /// From a nalgebra isometry.
    pub fn from_isometry(iso: &Isometry3<f64>) -> Self {
        Self { rotation: *iso.rotation.to_rotation_matrix().matrix(), translation: iso.translation.vector }
    }

    /// As a nalgebra isometry (the rotation is re-orthonormalised through a quaternion).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = nalgebra::Rotation3::from_matrix_unchecked(self.rotation);
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }

    /// Composition `x_ac = x_ab * x_bc`.
    #[inline]
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// Inverse transform `x_ba`.
    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rotation.transpose();
        Se3 { rotation: rt, translation: -(rt * self.translation) }
    }

    /// Transform a point from b- to a-coordinates.
    #[inline]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// Motion vector from b- to a-coordinates (Featherstone's X, RBDA eq. 2.24).
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rotation * m.ang;
        Motion { lin: self.rotation * m.lin + self.translation.cross(&ang), ang }
    }

    /// Motion vector from a- to b-coordinates (X⁻¹).
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion { lin: rt * (m.lin - self.translation.cross(&m.ang)), ang: rt * m.ang }
    }

    /// Force vector from b- to a-coordinates (X* = X⁻ᵀ, RBDA eq. 2.25).
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rotation * f.lin;
        Force { lin, ang: self.rotation * f.ang + self.translation.cross(&lin) }
    }

    /// Force vector from a- to b-coordinates.
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        let rt = self.rotation.transpose();
        Force { lin: rt * f.lin, ang: rt * (f.ang - self.translation.cross(&f.lin)) }
    }

    /// Spatial inertia from b- to a-coordinates (X* I X⁻¹, RBDA eq. 2.66), in (m, h, I_o) form.
    #[inline]
    pub fn act_inertia(&self, y: &Inertia) -> Inertia {
        let r = &self.rotation;
        let t = &self.translation;
        let h = r * y.h;
        // I_o' = R I_o Rᵀ − [h]×[t]× − [t]×[h]× − m [t]×[t]×, with [a]×[b]× = b aᵀ − (a·b) 1:
        // = R I_o Rᵀ + (2 h·t + m t·t) 1 − t hᵀ − h tᵀ − m t tᵀ (symmetric: six entries)
        let ri = r * y.i_o;
        let diag = 2.0 * h.dot(t) + y.mass * t.dot(t);
        let mut i_o = Matrix3::zeros();
        for a in 0..3 {
            for b in a..3 {
                let rir = ri[(a, 0)] * r[(b, 0)] + ri[(a, 1)] * r[(b, 1)] + ri[(a, 2)] * r[(b, 2)];
                let v =
                    rir - t[a] * h[b] - h[a] * t[b] - y.mass * t[a] * t[b] + if a == b { diag } else { 0.0 };
                i_o[(a, b)] = v;
                i_o[(b, a)] = v;
            }
        }
        Inertia { mass: y.mass, h: h + y.mass * t, i_o }
    }

    /// The 6×6 force transform X* (b → a) in [linear; angular] order: `[[R, 0], [[t]×R, R]]`.
    pub fn force_matrix(&self) -> Matrix6<f64> {
        let mut x = Matrix6::zeros();
        let tr = skew(&self.translation) * self.rotation;
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rotation);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr);
        x
    }
}

/// A spatial motion vector (twist, acceleration, joint axis): linear part first.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Linear part: velocity of the body-fixed point at the frame origin.
    pub lin: Vector3<f64>,
    /// Angular part.
    pub ang: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self { lin: Vector3::zeros(), ang: Vector3::zeros() }
    }

    /// From linear and angular parts.
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Self { lin, ang }
    }

    /// Motion cross product `self × m` (RBDA eq. 2.31).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion { lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang), ang: self.ang.cross(&m.ang) }
    }

    /// Force cross product `self ×* f` (RBDA eq. 2.32).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force { lin: self.ang.cross(&f.lin), ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin) }
    }

    /// Power pairing `f · self`.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    /// Scale by `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Motion {
        Motion { lin: self.lin * s, ang: self.ang * s }
    }

    /// As a 6-vector [linear; angular].
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
    }

    /// From a 6-vector [linear; angular].
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self { lin: Vector3::new(v[0], v[1], v[2]), ang: Vector3::new(v[3], v[4], v[5]) }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion { lin: self.lin + o.lin, ang: self.ang + o.ang }
    }
}

impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

/// A spatial force vector (wrench, momentum): force first, then moment about the frame origin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Linear part: the force.
    pub lin: Vector3<f64>,
    /// Angular part: the moment about the frame origin.
    pub ang: Vector3<f64>,
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self { lin: Vector3::zeros(), ang: Vector3::zeros() }
    }

    /// From force and moment.
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Self { lin, ang }
    }

    /// As a 6-vector [force; moment].
    #[inline]
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z)
    }

    /// From a 6-vector [force; moment].
    #[inline]
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self { lin: Vector3::new(v[0], v[1], v[2]), ang: Vector3::new(v[3], v[4], v[5]) }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force { lin: self.lin + o.lin, ang: self.ang + o.ang }
    }
}

impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.lin += o.lin;
        self.ang += o.ang;
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force { lin: self.lin - o.lin, ang: self.ang - o.ang }
    }
}

/// A spatial inertia in (m, h, I_o) form: mass, first moment `h = m c` and the rotational
/// inertia about the frame origin `I_o = I_c − m [c]×[c]×` (RBDA eq. 2.63).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass \[kg\].
    pub mass: f64,
    /// First moment of mass `m c` \[kg m\].
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin, in frame axes \[kg m²\].
    pub i_o: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// A massless inertia.
    pub fn zero() -> Self {
        Self { mass: 0.0, h: Vector3::zeros(), i_o: Matrix3::zeros() }
    }

    /// From mass, centre of mass `c` and the inertia tensor `i_c` about the centre of mass
    /// (all in the same frame).
    pub fn from_com(mass: f64, c: Vector3<f64>, i_c: Matrix3<f64>) -> Self {
        let sc = skew(&c);
        Self { mass, h: mass * c, i_o: i_c - mass * sc * sc }
    }

    /// Centre of mass (the origin when massless).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 { self.h / self.mass } else { Vector3::zeros() }
    }

    /// Rotational inertia about the centre of mass.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        let c = self.com();
        let sc = skew(&c);
        self.i_o + self.mass * sc * sc
    }

    /// The momentum `I v` (RBDA eq. 2.62).
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force { lin: self.mass * v.lin - self.h.cross(&v.ang), ang: self.i_o * v.ang + self.h.cross(&v.lin) }
    }

    /// The 6×6 matrix `[[m 1, −[h]×], [[h]×, I_o]]` in [linear; angular] order.
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut y = Matrix6::zeros();
        let sh = skew(&self.h);
        y.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * self.mass));
        y.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sh));
        y.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh);
        y.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.i_o);
        y
    }
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia { mass: self.mass + o.mass, h: self.h + o.h, i_o: self.i_o + o.i_o }
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample() -> (Se3, Motion, Force, Inertia) {
        let x = Se3::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0]);
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(-0.3, 0.7, 1.2));
        let f = Force::new(Vector3::new(0.2, -1.0, 3.0), Vector3::new(0.5, 0.1, -0.8));
        let i = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
        );
        (x, m, f, i)
    }

    #[test]
    fn power_is_frame_invariant() {
        let (x, m, f, _) = sample();
        let p_b = m.dot(&f);
        let p_a = x.act_motion(&m).dot(&x.act_force(&f));
        assert_relative_eq!(p_a, p_b, epsilon = 1e-12);
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert_relative_eq!(back.to_vector(), m.to_vector(), epsilon = 1e-12);
        let backf = x.inv_act_force(&x.act_force(&f));
        assert_relative_eq!(backf.to_vector(), f.to_vector(), epsilon = 1e-12);
    }

    #[test]
    fn inertia_transform_commutes_with_momentum() {
        let (x, m, _, i) = sample();
        // h_a = X* (I h_b) must equal (X* I X⁻¹)(X m)
        let lhs = x.act_force(&i.mul_motion(&m));
        let rhs = x.act_inertia(&i).mul_motion(&x.act_motion(&m));
        assert_relative_eq!(lhs.to_vector(), rhs.to_vector(), epsilon = 1e-12);
        assert_relative_eq!(i.to_matrix() * m.to_vector(), i.mul_motion(&m).to_vector(), epsilon = 1e-12);
        let xf = x.force_matrix();
        assert_relative_eq!(xf * f_vec(&i, &m), lhs.to_vector(), epsilon = 1e-12);
    }

    fn f_vec(i: &Inertia, m: &Motion) -> Vector6<f64> {
        i.mul_motion(m).to_vector()
    }

    #[test]
    fn cross_products_are_dual() {
        // (v ×* f) · m = −f · (v × m)
        let (_, m, f, _) = sample();
        let v = Motion::new(Vector3::new(0.4, 0.0, -1.0), Vector3::new(2.0, -0.1, 0.3));
        assert_relative_eq!(m.dot(&v.cross_force(&f)), -v.cross(&m).dot(&f), epsilon = 1e-12);
    }

    #[test]
    fn com_roundtrip() {
        let (_, _, _, i) = sample();
        assert_relative_eq!(i.com(), Vector3::new(0.1, -0.05, 0.2), epsilon = 1e-14);
        assert_relative_eq!(
            i.inertia_about_com(),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2),
            epsilon = 1e-14
        );
    }
}
