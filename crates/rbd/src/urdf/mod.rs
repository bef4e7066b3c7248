//! URDF → [`Model`]: the bounds scan of the text, parsing (urdf-rs 0.10) and validation into
//! the tree description of the model, then the model's depth-first build.
//!
//! What is supported and what the loader does with urdf-rs's silent defaults:
//! - Fixed-base kinematic trees of any shape. The root link (the one link that is no joint's
//!   child) is the world. Several roots, a link that is the child of two joints, unknown link
//!   names and duplicate names are [`RbdError::Topology`] errors.
//! - Joints `revolute`, `continuous`, `prismatic` (one coordinate each) and `fixed` (the child
//!   link is merged into the parent body and stays a named frame). `floating`, `planar`,
//!   `spherical` and `<mimic>` are [`RbdError::Unsupported`], naming the joint (mimic joints
//!   load as independent joints with [`LoadOptions::mimic_as_independent`], as in Pinocchio).
//! - A missing `<axis>` is (1, 0, 0): that is the URDF specification's default and urdf-rs's.
//!   The axis is normalised; a zero axis is an error.
//! - A missing `<inertial>` is mass 0 and zero inertia (urdf-rs's default, and the URDF spec's):
//!   loaded, and listed as [`ModelWarning::Massless`] for links moved by a joint.
//! - A missing `<limit>` on a revolute/prismatic joint reads as all zeros: a zero velocity or
//!   effort limit and an empty position range are taken as "no limit" (±∞) and listed as
//!   [`ModelWarning::MissingLimit`]. Continuous joints have no position limits.
//! - The inertia tensor is given about the CoM in the `<inertial><origin>` frame (with rpy); it
//!   is rotated into the link frame. Negative mass, a non-finite value or a tensor that is not
//!   positive semi-definite is an error naming the link; a triangle-inequality violation is a
//!   [`ModelWarning::TriangleInequality`] (an error with [`LoadOptions::strict`]).
//! - Joint order is depth first from the root, children in URDF order (`Model::joint_names`).
//! - Bounds ([`crate::limits`]): the text is scanned by a streaming XML tokenizer before the
//!   XML parser sees it: at most [`MAX_URDF_BYTES`](crate::limits::MAX_URDF_BYTES) bytes, no NUL byte
//!   ([`RbdError::UrdfNul`]), no `<!DOCTYPE>` (a URDF needs no DTD or entity declaration;
//!   [`RbdError::UrdfDoctype`]), no processing instruction with `?` inside, and at most
//!   [`MAX_URDF_DEPTH`](crate::limits::MAX_URDF_DEPTH) levels of element nesting
//!   ([`RbdError::UrdfTooDeep`]; comments, CDATA, processing instructions, self-closing tags and
//!   quoted `>` are no levels). `quat_xyzw` must be four finite numbers of length in
//!   \[1e-12, 1e12\] (normalised; NaN or `0 0 0 0` is an error, not the identity). Limits written
//!   as `inf`/`-inf` (or overflowing, `1e400`) are errors: a joint without position limits is
//!   `continuous`. Lengths `<=`
//!   [`MAX_LENGTH`], masses `<=` [`MAX_MASS`], inertia entries `<=` [`MAX_INERTIA`], no
//!   subnormal mass or inertia entry ([`RbdError::OutOfRange`] naming the link or joint). An axis
//!   is normalised with a scaled norm (so `1e300 1e300 0` is the unit diagonal); an axis shorter
//!   than 1e-12 is an error. Negative velocity or effort limits and `lower >= upper` position
//!   limits are [`RbdError::InvalidValue`] errors (`lower = upper = 0`, what a missing `<limit>`
//!   reads as, is "no limit").

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::build::build;
use crate::error::{Num, RbdError, Result};
use crate::limits::{MAX_INERTIA, MAX_LENGTH, MAX_MASS};

use crate::model::tree::{JointDesc, JointDescKind, LinkDesc, TreeDesc};
use crate::model::{JointKind, JointLimits, LoadOptions, Model, ModelWarning};
use crate::spatial::{Inertia, Se3};
use crate::validate;

mod prescan;

/// Relative tolerance of the inertia checks (scaled by the largest principal moment).
const INERTIA_TOL: f64 = 1e-10;

impl Model {
    /// Load a model from a URDF file (see [the module docs](self) for what is supported).
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        Self::from_urdf_file_with(path, LoadOptions::default())
    }

    /// Load a model from a URDF file with options. The file is read with
    /// [`hfic_io::read_text`] (`Input::Urdf`): a regular file of at most
    /// [`crate::limits::MAX_URDF_BYTES`] bytes of UTF-8 text. A missing file is
    /// [`RbdError::Io`]; a device (`/dev/zero`), FIFO or folder, a larger file or one that is
    /// not text is [`RbdError::Read`], without reading it (whole).
    pub fn from_urdf_file_with(path: impl AsRef<std::path::Path>, options: LoadOptions) -> Result<Self> {
        let text = hfic_io::read_text(path.as_ref(), hfic_io::Input::Urdf)?;
        Self::from_urdf_str_with(&text, options)
    }

    /// Load a model from URDF text.
    pub fn from_urdf_str(urdf: &str) -> Result<Self> {
        Self::from_urdf_str_with(urdf, LoadOptions::default())
    }

    /// Load a model from URDF text with options.
    pub fn from_urdf_str_with(urdf: &str, options: LoadOptions) -> Result<Self> {
        let tree = parse(urdf, options)?;
        build(tree, options)
    }
}

fn finite_or(element: &'static str, name: &str, what: &str, v: &[f64]) -> Result<()> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(RbdError::InvalidValue {
            element,
            name: name.to_owned(),
            what: format!("{what} is not finite ({x})"),
        });
    }
    Ok(())
}

/// Parse and validate URDF text into a tree description.
fn parse(text: &str, options: LoadOptions) -> Result<TreeDesc> {
    prescan::prescan(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| RbdError::Urdf { message: e.to_string() })?;
    let mut warnings = Vec::new();
    let mut inertia_issues = Vec::new();

    // links: inertia in the link frame, validated
    let mut link_index = HashMap::new();
    let mut links = Vec::with_capacity(robot.links.len());
    for l in &robot.links {
        if link_index.insert(l.name.clone(), links.len()).is_some() {
            return Err(RbdError::Topology { message: format!("duplicate link name '{}'", l.name) });
        }
        let inr = &l.inertial;
        let m = inr.mass.value;
        let t = &inr.inertia;
        let vals = [m, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
        finite_or("link", &l.name, "inertial value", &vals)?;
        finite_or("link", &l.name, "inertial origin", &[inr.origin.xyz.0, inr.origin.rpy.0].concat())?;
        if m < 0.0 {
            return Err(RbdError::NegativeMass { link: l.name.clone(), mass: m });
        }
        validate::bounded("link", &l.name, "mass [kg]", &[m], MAX_MASS, "<= 1e9 kg")?;
        let entries = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
        validate::bounded(
            "link",
            &l.name,
            "inertia entry [kg m²]",
            &entries,
            MAX_INERTIA,
            "|I_ij| <= 1e12 kg m²",
        )?;
        validate::not_subnormal("link", &l.name, "mass [kg]", &[m])?;
        validate::not_subnormal("link", &l.name, "inertia entry [kg m²]", &entries)?;
        validate::bounded("link", &l.name, "CoM offset [m]", &inr.origin.xyz.0, MAX_LENGTH, "|x| <= 1e6 m")?;
        let i_com = Matrix3::new(t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz);
        let mut ev = SymmetricEigen::new(i_com).eigenvalues;
        ev.as_mut_slice().sort_by(f64::total_cmp);
        let ev = [ev[0], ev[1], ev[2]];
        let scale = ev[2].abs().max(f64::MIN_POSITIVE);
        if ev[0] < -INERTIA_TOL * scale {
            return Err(RbdError::InertiaNotPsd { link: l.name.clone(), eigenvalues: ev });
        }
        if ev[0] + ev[1] < ev[2] - INERTIA_TOL * scale {
            inertia_issues.push((l.name.clone(), ev));
        }
        let frame = Se3::from_xyz_rpy(inr.origin.xyz.0, inr.origin.rpy.0);
        let i_link = frame.rotation * i_com * frame.rotation.transpose();
        links.push(LinkDesc {
            name: l.name.clone(),
            inertia: Inertia::from_com(m, frame.translation, i_link),
        });
    }

    // joints: topology and kinematics
    let mut joint_names = HashMap::new();
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    let mut children = vec![Vec::new(); links.len()];
    let mut joints = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        if joint_names.insert(j.name.clone(), ()).is_some() {
            return Err(RbdError::Topology { message: format!("duplicate joint name '{}'", j.name) });
        }
        let unsupported = |what: String| RbdError::Unsupported { joint: j.name.clone(), what };
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointDescKind::Movable(JointKind::Revolute),
            urdf_rs::JointType::Continuous => JointDescKind::Movable(JointKind::Continuous),
            urdf_rs::JointType::Prismatic => JointDescKind::Movable(JointKind::Prismatic),
            urdf_rs::JointType::Fixed => JointDescKind::Fixed,
            urdf_rs::JointType::Floating => return Err(unsupported("type 'floating'".into())),
            urdf_rs::JointType::Planar => return Err(unsupported("type 'planar'".into())),
            urdf_rs::JointType::Spherical => return Err(unsupported("type 'spherical'".into())),
        };
        if let Some(m) = &j.mimic {
            if !options.mimic_as_independent {
                return Err(unsupported(format!("<mimic joint=\"{}\">", m.joint)));
            }
            warnings.push(ModelWarning::MimicIgnored { joint: j.name.clone(), of: m.joint.clone() });
        }
        let find = |name: &str, role: &str| {
            link_index.get(name).copied().ok_or_else(|| RbdError::Topology {
                message: format!("joint '{}' names unknown {role} link '{name}'", j.name),
            })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        if let Some(other) = parent_of[child] {
            return Err(RbdError::Topology {
                message: format!(
                    "link '{}' is the child of two joints ('{}' and '{}')",
                    j.child.link, robot.joints[other].name, j.name
                ),
            });
        }
        parent_of[child] = Some(joints.len());
        children[parent].push(joints.len());
        finite_or("joint", &j.name, "origin", &[j.origin.xyz.0, j.origin.rpy.0].concat())?;
        validate::bounded("joint", &j.name, "origin xyz [m]", &j.origin.xyz.0, MAX_LENGTH, "|x| <= 1e6 m")?;
        finite_or("joint", &j.name, "axis", &j.axis.xyz.0)?;
        // scaled norm: no overflow for 1e300 components, no underflow for tiny ones
        let axis = Vector3::from(j.axis.xyz.0);
        let scale = axis.amax();
        let norm = if scale > 0.0 { (axis / scale).norm() * scale } else { 0.0 };
        if matches!(kind, JointDescKind::Movable(_)) && norm < 1e-12 {
            return Err(RbdError::InvalidValue {
                element: "joint",
                name: j.name.clone(),
                what: format!("axis has zero length (|axis| = {}, must be >= 1e-12)", Num(norm)),
            });
        }
        let axis = if scale > 0.0 { (axis / scale).normalize() } else { Vector3::x() };
        let limits = read_limits(j, kind, &mut warnings)?;
        joints.push(JointDesc {
            name: j.name.clone(),
            kind,
            child,
            origin: Se3::from_xyz_rpy(j.origin.xyz.0, j.origin.rpy.0),
            axis,
            limits,
        });
    }

    // exactly one root, and every link reachable from it (no cycles)
    if links.is_empty() {
        return Err(RbdError::Topology { message: "no links (a URDF needs at least a root <link>)".into() });
    }
    let roots: Vec<usize> = (0..links.len()).filter(|&l| parent_of[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(RbdError::Topology {
                message: "no root link (every link is a child: a cycle)".into(),
            });
        }
        many => {
            // the first 20 names, then "… and N more": one short line for 100,000 roots
            let names = crate::model::name_list(many.iter().map(|&l| links[l].name.as_str()));
            return Err(RbdError::Topology {
                message: format!("several root links ({}; a tree has one): {names}", many.len()),
            });
        }
    };
    let mut seen = vec![false; links.len()];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        seen[l] = true;
        stack.extend(children[l].iter().map(|&j| joints[j].child));
    }
    if let Some(l) = seen.iter().position(|s| !s) {
        return Err(RbdError::Topology {
            message: format!("link '{}' is not connected to the root (cycle)", links[l].name),
        });
    }

    Ok(TreeDesc { name: robot.name.clone(), links, joints, children, root, warnings, inertia_issues })
}

fn read_limits(
    j: &urdf_rs::Joint,
    kind: JointDescKind,
    warnings: &mut Vec<ModelWarning>,
) -> Result<JointLimits> {
    let l = &j.limit;
    let inf = f64::INFINITY;
    let JointDescKind::Movable(kind) = kind else {
        return Ok(JointLimits { lower: -inf, upper: inf, velocity: inf, effort: inf });
    };
    for (what, v) in [("lower", l.lower), ("upper", l.upper), ("velocity", l.velocity), ("effort", l.effort)]
    {
        if v.is_nan() {
            return Err(RbdError::InvalidValue {
                element: "joint",
                name: j.name.clone(),
                what: format!("limit {what} is NaN"),
            });
        }
    }
    let mut missing = |which| warnings.push(ModelWarning::MissingLimit { joint: j.name.clone(), which });
    let (lower, upper) = if kind == JointKind::Continuous {
        (-inf, inf)
    } else if l.upper > l.lower {
        (l.lower, l.upper)
    } else if l.upper == l.lower && l.lower == 0.0 {
        missing("position");
        (-inf, inf)
    } else if l.upper == l.lower {
        return Err(RbdError::InvalidValue {
            element: "joint",
            name: j.name.clone(),
            what: format!(
                "position limits lower = upper = {}: lower must be < upper (a joint that cannot move is type=\"fixed\")",
                Num(l.lower)
            ),
        });
    } else {
        return Err(RbdError::InvalidValue {
            element: "joint",
            name: j.name.clone(),
            what: format!(
                "position limits lower {} > upper {}: lower must be < upper",
                Num(l.lower),
                Num(l.upper)
            ),
        });
    };
    for (which, v) in [("velocity", l.velocity), ("effort", l.effort)] {
        if v < 0.0 {
            return Err(RbdError::InvalidValue {
                element: "joint",
                name: j.name.clone(),
                what: format!("limit {which} = {} is negative (must be >= 0; 0 means no limit)", Num(v)),
            });
        }
    }
    let mut positive = |v: f64, which| {
        if v > 0.0 {
            v
        } else {
            missing(which);
            inf
        }
    };
    let velocity = positive(l.velocity, "velocity");
    let effort = positive(l.effort, "effort");
    Ok(JointLimits { lower, upper, velocity, effort })
}
