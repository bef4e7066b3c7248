//! The validated tree description of a robot, before fixed joints are merged: links with their
//! inertias, joints with their kinematics and limits, and the topology. A parser produces it
//! (`crate::urdf`), `crate::build` turns it into a [`Model`](crate::Model), and the model keeps
//! it so that `Model::reduced` can lock joints and build again. It knows no file format.

use nalgebra::Vector3;

use super::joint::{Joint, JointKind, JointLimits};
use super::load::ModelWarning;
use crate::spatial::{Inertia, Se3};

#[derive(Clone, Debug)]
pub(crate) struct LinkDesc {
    pub(crate) name: String,
    /// Inertia in the link frame.
    pub(crate) inertia: Inertia,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointDescKind {
    Movable(JointKind),
    Fixed,
}

#[derive(Clone, Debug)]
pub(crate) struct JointDesc {
    pub(crate) name: String,
    pub(crate) kind: JointDescKind,
    pub(crate) child: usize,
    pub(crate) origin: Se3,
    pub(crate) axis: Vector3<f64>,
    pub(crate) limits: JointLimits,
}

/// The validated tree, before fixed joints are merged. Kept by the model for `reduced`.
#[derive(Clone, Debug)]
pub(crate) struct TreeDesc {
    pub(crate) name: String,
    pub(crate) links: Vec<LinkDesc>,
    pub(crate) joints: Vec<JointDesc>,
    /// Joint indices leaving each link, in URDF order.
    pub(crate) children: Vec<Vec<usize>>,
    pub(crate) root: usize,
    pub(crate) warnings: Vec<ModelWarning>,
    pub(crate) inertia_issues: Vec<(String, [f64; 3])>,
}

impl TreeDesc {
    /// Turn a movable joint into a fixed one at position `q` (`Model::reduced`).
    pub(crate) fn lock(&mut self, name: &str, q: f64) {
        if let Some(j) = self.joints.iter_mut().find(|j| j.name == name)
            && let JointDescKind::Movable(kind) = j.kind
        {
            let joint = Joint { name: j.name.clone(), kind, axis: j.axis, limits: j.limits };
            j.origin = j.origin.compose(&joint.transform(q));
            j.kind = JointDescKind::Fixed;
        }
    }
}
