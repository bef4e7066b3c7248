//! Movable joints: kind, unit axis and limits, the joint transform X_J(q), the placement of a
//! child body in its parent, and the motion subspace S.

use nalgebra::{Matrix3, Vector3};

use crate::spatial::{Motion, Se3, skew};

/// The kind of a movable joint (fixed joints are merged into their parent body).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about `axis`, with position limits.
    Revolute,
    /// Rotation about `axis` without position limits (one coordinate, the angle: nq = nv = 1).
    Continuous,
    /// Translation along `axis`.
    Prismatic,
}

/// Limits of one movable joint. A limit the URDF does not give is ±∞.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit \[rad or m\] (−∞ for continuous joints).
    pub lower: f64,
    /// Upper position limit \[rad or m\] (+∞ for continuous joints).
    pub upper: f64,
    /// Velocity limit (absolute) \[rad/s or m/s\]; +∞ when not given.
    pub velocity: f64,
    /// Effort limit (absolute) \[Nm or N\]; +∞ when not given.
    pub effort: f64,
}

/// A movable joint: its kind, its unit axis in the joint (= child body) frame and its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name from the URDF.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
}

impl Joint {
    /// The joint transform `X_J(q)`: placement of the child body frame in the joint frame.
    #[inline]
    pub fn transform(&self, q: f64) -> Se3 {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                // Rodrigues: R = I + sin q [a]× + (1 − cos q)[a]×²
                let (s, c) = q.sin_cos();
                let a = &self.axis;
                let k = skew(a);
                Se3 {
                    rotation: Matrix3::identity() + k * s + k * k * (1.0 - c),
                    translation: Vector3::zeros(),
                }
            }
            JointKind::Prismatic => Se3 { rotation: Matrix3::identity(), translation: self.axis * q },
        }
    }

    /// `x_tree X_J(q)`: the placement of the child body in the parent body, composed without
    /// forming X_J (the hot path of every algorithm). Revolute joints about a coordinate axis
    /// (the common case) rotate two columns of R_T by (cos q, sin q); other axes use the closed
    /// form R_J = c I + s \[a\]× + (1 − c) a aᵀ.
    #[inline]
    pub fn placement_in_parent(&self, x_tree: &Se3, q: f64) -> Se3 {
        let r = &x_tree.rotation;
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => {
                let (s, c) = q.sin_cos();
                let a = &self.axis;
                // a rotation about ±e_k mixes the two other columns of R_T
                let aligned = |k: usize| a[k].abs() == 1.0 && a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0;
                for k in 0..3 {
                    if aligned(k) {
                        let s = s * a[k];
                        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                        let (ci, cj) = (r.column(i).into_owned(), r.column(j).into_owned());
                        let mut rot = *r;
                        rot.set_column(i, &(ci * c + cj * s));
                        rot.set_column(j, &(cj * c - ci * s));
                        return Se3 { rotation: rot, translation: x_tree.translation };
                    }
                }
                let k = skew(a);
                let rj = Matrix3::identity() * c + k * s + a * a.transpose() * (1.0 - c);
                Se3 { rotation: r * rj, translation: x_tree.translation }
            }
            JointKind::Prismatic => {
                Se3 { rotation: *r, translation: x_tree.translation + r * (self.axis * q) }
            }
        }
    }

    /// The motion subspace `S` (a unit twist in the child body frame, RBDA Table 4.1).
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Motion::new(Vector3::zeros(), self.axis),
            JointKind::Prismatic => Motion::new(self.axis, Vector3::zeros()),
        }
    }
}

/// Test joints of `kind` about every signed coordinate axis and one unaligned axis (the cases
/// `JointAxis` tells apart).
#[cfg(test)]
pub(crate) fn test_joints(kind: JointKind) -> Vec<Joint> {
    let axes = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
        Vector3::new(0.0, 0.6, 0.8),
    ];
    let limits = JointLimits { lower: -1.0, upper: 1.0, velocity: 1.0, effort: 1.0 };
    axes.into_iter().map(|axis| Joint { name: "j".into(), kind, axis, limits }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placement_in_parent_equals_the_composition() {
        let x_tree = Se3::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.7, 1.1]);
        for kind in [JointKind::Revolute, JointKind::Prismatic] {
            for j in test_joints(kind) {
                let axis = j.axis;
                for q in [-2.0, 0.3, 1.7] {
                    let a = j.placement_in_parent(&x_tree, q);
                    let b = x_tree.compose(&j.transform(q));
                    assert!(
                        (a.rotation - b.rotation).amax() < 1e-15
                            && (a.translation - b.translation).amax() < 1e-15,
                        "{kind:?} {axis:?}"
                    );
                }
            }
        }
    }
}
