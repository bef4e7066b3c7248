//! URDF → [`Model`]: parsing (urdf-rs 0.10), validation, and the depth-first tree build.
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
//! - Bounds ([`crate::limits`]): the text is scanned before the XML parser sees it (at most
//!   [`MAX_URDF_BYTES`] bytes and [`MAX_URDF_DEPTH`] levels of nesting, counted past comments,
//!   CDATA, processing instructions, self-closing tags and quoted `>`); lengths `<=`
//!   [`MAX_LENGTH`], masses `<=` [`MAX_MASS`], inertia entries `<=` [`MAX_INERTIA`], no
//!   subnormal mass or inertia entry ([`RbdError::OutOfRange`] naming the link or joint). An axis
//!   is normalised with a scaled norm (so `1e300 1e300 0` is the unit diagonal); an axis shorter
//!   than 1e-12 is an error. Negative velocity or effort limits and `lower >= upper` position
//!   limits are [`RbdError::InvalidValue`] errors (`lower = upper = 0`, what a missing `<limit>`
//!   reads as, is "no limit").

use std::collections::{HashMap, HashSet};

use nalgebra::{DVector, Matrix3, SymmetricEigen, Vector3};

use crate::error::{Num, RbdError, Result};
use crate::limits::{MAX_INERTIA, MAX_LENGTH, MAX_MASS, MAX_URDF_BYTES, MAX_URDF_DEPTH};
use crate::model::{Body, Frame, FrameKind, Joint, JointKind, JointLimits, LoadOptions, Model, ModelWarning};
use crate::spatial::{Inertia, Se3};
use crate::validate;

/// Relative tolerance of the inertia checks (scaled by the largest principal moment).
const INERTIA_TOL: f64 = 1e-10;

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

/// The validated URDF tree, before fixed joints are merged. Kept by the model for `reduced`.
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

/// Index just past the first `pat` at or after `from` (or the end of the text).
fn skip_past(b: &[u8], from: usize, pat: &[u8]) -> usize {
    let from = from.min(b.len());
    b[from..].windows(pat.len()).position(|w| w == pat).map_or(b.len(), |p| from + p + pat.len())
}

/// The bounds checked before the XML parser sees the text: size and element nesting depth
/// (serde-xml-rs recurses per level, so deep nesting would overflow the stack). One linear
/// scan; comments, CDATA sections, `<?…?>`, `<!DOCTYPE …>`, self-closing tags and quoted
/// attribute values (which may contain `>` or `/`) do not count as levels.
pub(crate) fn prescan(text: &str) -> Result<()> {
    let b = text.as_bytes();
    let n = b.len();
    if n > MAX_URDF_BYTES {
        return Err(RbdError::UrdfTooLarge { bytes: n, limit: MAX_URDF_BYTES });
    }
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(p) = b[i..].iter().position(|&c| c == b'<') {
        i += p;
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(b, i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(b, i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(b, i + 2, b"?>");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(b, i + 2, b">");
        } else {
            // a start tag or a declaration: up to the '>' outside quotes (and, for <!…>, outside [ ])
            let decl = rest.starts_with(b"<!");
            let (mut j, mut quote, mut bracket, mut prev) = (i + 1, 0u8, 0usize, 0u8);
            while j < n {
                let c = b[j];
                if quote != 0 {
                    if c == quote {
                        quote = 0;
                    }
                } else if c == b'"' || c == b'\'' {
                    quote = c;
                } else if decl && c == b'[' {
                    bracket += 1;
                } else if decl && c == b']' {
                    bracket = bracket.saturating_sub(1);
                } else if c == b'>' && bracket == 0 {
                    break;
                }
                prev = c;
                j += 1;
            }
            if !decl && prev != b'/' {
                depth += 1;
                if depth > MAX_URDF_DEPTH {
                    let line = 1 + b[..i].iter().filter(|&&c| c == b'\n').count();
                    return Err(RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, line });
                }
            }
            i = (j + 1).min(n);
        }
        if i >= n {
            break;
        }
    }
    Ok(())
}

/// Parse and validate URDF text into a tree description.
pub(crate) fn parse(text: &str, options: LoadOptions) -> Result<TreeDesc> {
    prescan(text)?;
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
            let names: Vec<&str> = many.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(RbdError::Topology { message: format!("several root links: {}", names.join(", ")) });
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

/// Build the model: depth-first traversal from the root, merging fixed joints.
pub(crate) fn build(tree: TreeDesc, options: LoadOptions) -> Result<Model> {
    let mut warnings = tree.warnings.clone();
    for (link, moments) in &tree.inertia_issues {
        if options.strict {
            return Err(RbdError::TriangleInequality { link: link.clone(), moments: *moments });
        }
        warnings.push(ModelWarning::TriangleInequality { link: link.clone(), moments: *moments });
    }

    // depth first over joints, bodies numbered in visiting order (so parent(i) < i)
    let mut bodies: Vec<Body> = Vec::new();
    let mut frames: Vec<Frame> = Vec::new();
    let root = &tree.links[tree.root];
    frames.push(Frame {
        name: root.name.clone(),
        body: None,
        placement: Se3::identity(),
        kind: FrameKind::Link,
    });

    // stack entries: (joint index, parent body, placement of the joint's parent link in that body)
    let mut frame_names: HashSet<String> = HashSet::with_capacity(2 * tree.links.len());
    frame_names.insert(root.name.clone());
    let mut stack: Vec<(usize, Option<usize>, Se3)> =
        tree.children[tree.root].iter().rev().map(|&j| (j, None, Se3::identity())).collect();
    while let Some((ji, parent_body, x_parent_link)) = stack.pop() {
        let j = &tree.joints[ji];
        let child = &tree.links[j.child];
        let x_joint = x_parent_link.compose(&j.origin);
        // (body of the child link, placement of the child link in that body)
        let (body, x_child) = match j.kind {
            JointDescKind::Fixed => {
                if let Some(b) = parent_body {
                    bodies[b].inertia += x_joint.act_inertia(&child.inertia);
                }
                (parent_body, x_joint)
            }
            JointDescKind::Movable(kind) => {
                bodies.push(Body {
                    link: child.name.clone(),
                    joint: Joint { name: j.name.clone(), kind, axis: j.axis, limits: j.limits },
                    parent: parent_body,
                    x_tree: x_joint,
                    inertia: child.inertia,
                });
                (Some(bodies.len() - 1), Se3::identity())
            }
        };
        frames.push(Frame { name: child.name.clone(), body, placement: x_child, kind: FrameKind::Link });
        frame_names.insert(child.name.clone());
        if frame_names.insert(j.name.clone()) {
            frames.push(Frame { name: j.name.clone(), body, placement: x_child, kind: FrameKind::Joint });
        }
        stack.extend(tree.children[j.child].iter().rev().map(|&c| (c, body, x_child)));
    }

    for b in &bodies {
        if b.inertia.mass == 0.0 && b.inertia.i_o.norm() == 0.0 {
            warnings.push(ModelWarning::Massless { link: b.link.clone() });
        }
    }
    let n = bodies.len();
    let lim =
        |f: fn(&JointLimits) -> f64| DVector::from_iterator(n, bodies.iter().map(|b| f(&b.joint.limits)));
    let (lower, upper, velocity, effort) =
        (lim(|l| l.lower), lim(|l| l.upper), lim(|l| l.velocity), lim(|l| l.effort));
    Ok(Model {
        name: tree.name.clone(),
        root_link: root.name.clone(),
        parents: bodies.iter().map(|b| b.parent.unwrap_or(usize::MAX)).collect(),
        bodies,
        frames,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        warnings,
        lower,
        upper,
        velocity,
        effort,
        options,
        tree,
        user_frames: Vec::new(),
        armature: DVector::zeros(n),
    })
}
