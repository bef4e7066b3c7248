//! The joint axis classified once at build time (Pinocchio's JointModelRX/RY/RZ versus
//! RevoluteUnaligned): a revolute joint about ±x, ±y or ±z of its frame has a unit-vector motion
//! subspace, so its placement is two column rotations of `R_T` and its world axis a signed
//! column of the body rotation — no branch on the axis values in the hot loops.

use nalgebra::{Matrix3, Vector3, Vector6};

use super::joint::{Joint, JointKind};
use crate::spatial::{Se3, skew};

/// A one-DoF joint's motion subspace, by the cheapest closed form that computes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointAxis {
    /// Rotation about `sign · e_k` (k = 0, 1, 2).
    RevoluteAligned { k: usize, sign: f64 },
    /// Rotation about a unit axis that is not a coordinate axis.
    Revolute(Vector3<f64>),
    /// Translation along a unit axis.
    Prismatic(Vector3<f64>),
}

impl JointAxis {
    /// The classification of `joint` (exactly ±e_k: the other two components are 0).
    pub(crate) fn of(joint: &Joint) -> Self {
        let a = joint.axis;
        match joint.kind {
            JointKind::Prismatic => JointAxis::Prismatic(a),
            JointKind::Revolute | JointKind::Continuous => (0..3)
                .find(|&k| a[k].abs() == 1.0 && a[(k + 1) % 3] == 0.0 && a[(k + 2) % 3] == 0.0)
                .map_or(JointAxis::Revolute(a), |k| JointAxis::RevoluteAligned { k, sign: a[k] }),
        }
    }

    /// `x_tree X_J(q)`, the placement of the child body in its parent (same arithmetic as
    /// [`Joint::placement_in_parent`]).
    #[inline(always)]
    pub(crate) fn placement_in_parent(&self, x_tree: &Se3, q: f64) -> Se3 {
        let r = &x_tree.rotation;
        match *self {
            JointAxis::RevoluteAligned { k, sign } => {
                let (s, c) = q.sin_cos();
                let s = s * sign;
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let (ci, cj) = (r.column(i).into_owned(), r.column(j).into_owned());
                let mut rot = *r;
                rot.set_column(i, &(ci * c + cj * s));
                rot.set_column(j, &(cj * c - ci * s));
                Se3 { rotation: rot, translation: x_tree.translation }
            }
            JointAxis::Revolute(a) => {
                let (s, c) = q.sin_cos();
                let rj = Matrix3::identity() * c + skew(&a) * s + a * a.transpose() * (1.0 - c);
                Se3 { rotation: r * rj, translation: x_tree.translation }
            }
            JointAxis::Prismatic(a) => Se3 { rotation: *r, translation: x_tree.translation + r * (a * q) },
        }
    }

    /// The joint axis of a body placed at `x` (body → world) as a unit twist at the world
    /// origin, [linear; angular]: `S = X S_J` = (t × R a, R a) for a rotation, (R a, 0) for a
    /// translation.
    #[inline(always)]
    pub(crate) fn world_axis(&self, x: &Se3) -> Vector6<f64> {
        let r = &x.rotation;
        match *self {
            JointAxis::RevoluteAligned { k, sign } => {
                let w = r.column(k) * sign;
                let v = x.translation.cross(&w);
                Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
            }
            JointAxis::Revolute(a) => {
                let w = r * a;
                let v = x.translation.cross(&w);
                Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
            }
            JointAxis::Prismatic(a) => {
                let v = r * a;
                Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equals_the_joint_model() {
        let x = Se3::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, -0.7, 1.1]);
        for kind in [JointKind::Revolute, JointKind::Continuous, JointKind::Prismatic] {
            for j in crate::model::joint::test_joints(kind) {
                let axis = j.axis;
                let ax = JointAxis::of(&j);
                for q in [-2.0, 0.3, 1.7] {
                    let a = ax.placement_in_parent(&x, q);
                    let b = j.placement_in_parent(&x, q);
                    assert_eq!(a, b, "{kind:?} {axis:?}");
                }
                let s = x.act_motion(&j.motion_subspace()).to_vector();
                assert!((ax.world_axis(&x) - s).amax() < 1e-15, "{kind:?} {axis:?}");
            }
        }
    }
}
