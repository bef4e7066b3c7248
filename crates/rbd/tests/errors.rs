//! Every bad input gives a typed error that says what was wrong and where.

mod common;

use nalgebra::DVector;
use rbd::{FrameId, LoadOptions, Model, ModelWarning, RbdError, Se3, Workspace};

/// A two-link chain with placeholders for the pieces each test varies.
fn chain(joint2_type: &str, extra_joint: &str, link2_inertial: &str) -> String {
    format!(
        r#"<robot name="chain">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2">{link2_inertial}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="j2" type="{joint2_type}"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>{extra_joint}</joint>
</robot>"#
    )
}

const GOOD_INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>"#;

fn load(s: &str) -> Result<Model, RbdError> {
    Model::from_urdf_str(s)
}

#[test]
fn good_chain_loads_without_warnings() {
    let m = load(&chain("revolute", "", GOOD_INERTIAL)).unwrap();
    assert_eq!(m.nv(), 2);
    assert!(m.warnings().is_empty());
}

#[test]
fn malformed_xml_carries_the_parser_message() {
    let e = load("<robot name='x'><link name='a'></robot>").unwrap_err();
    let RbdError::Urdf { message } = &e else { panic!("{e:?}") };
    assert!(!message.is_empty());
    assert!(e.to_string().starts_with("malformed URDF"), "{e}");
    let e = load(&chain("revolute", "", GOOD_INERTIAL).replace(r#"velocity="1"/></joint>"#, "/></joint>"))
        .unwrap_err();
    assert!(matches!(e, RbdError::Urdf { .. }), "missing velocity attribute: {e}");
}

#[test]
fn missing_file_is_an_io_error_with_the_path() {
    let e = Model::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(&e, RbdError::Io { path, .. } if path.contains("nonexistent")), "{e}");
}

#[test]
fn unsupported_joint_types_name_the_joint() {
    for t in ["floating", "planar", "spherical"] {
        let e = load(&chain(t, "", GOOD_INERTIAL)).unwrap_err();
        let RbdError::Unsupported { joint, what } = &e else { panic!("{t}: {e:?}") };
        assert_eq!(joint, "j2");
        assert!(what.contains(t), "{what}");
    }
}

#[test]
fn mimic_is_unsupported_unless_asked_for() {
    let s = chain("revolute", r#"<mimic joint="j1" multiplier="2"/>"#, GOOD_INERTIAL);
    let e = load(&s).unwrap_err();
    assert!(
        matches!(&e, RbdError::Unsupported { joint, what } if joint == "j2" && what.contains("mimic")),
        "{e}"
    );
    let m = Model::from_urdf_str_with(&s, LoadOptions { mimic_as_independent: true, ..Default::default() })
        .unwrap();
    assert_eq!(m.nv(), 2);
    assert!(
        matches!(&m.warnings()[0], ModelWarning::MimicIgnored { joint, of } if joint == "j2" && of == "j1")
    );
}

#[test]
fn negative_mass_names_the_link() {
    let bad = GOOD_INERTIAL.replace(r#"mass value="0.5""#, r#"mass value="-0.5""#);
    let e = load(&chain("revolute", "", &bad)).unwrap_err();
    assert!(matches!(&e, RbdError::NegativeMass { link, mass } if link == "l2" && *mass == -0.5), "{e}");
}

#[test]
fn non_psd_inertia_names_the_link() {
    let bad = GOOD_INERTIAL.replace(r#"ixy="0""#, r#"ixy="0.01""#);
    let e = load(&chain("revolute", "", &bad)).unwrap_err();
    assert!(
        matches!(&e, RbdError::InertiaNotPsd { link, eigenvalues } if link == "l2" && eigenvalues[0] < 0.0),
        "{e}"
    );
    // the raw LWR IV+ inertial set (fact sheet §2.1) is not physically consistent
    let e = Model::from_urdf_file(common::repo("tests/data/lwr4plus_raw.urdf")).unwrap_err();
    assert!(matches!(&e, RbdError::InertiaNotPsd { link, .. } if link == "lwr_link_1"), "{e}");
}

#[test]
fn triangle_inequality_is_a_warning_or_a_strict_error() {
    // PSD but I1 + I2 < I3
    let bad = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="0.005""#);
    let s = chain("revolute", "", &bad);
    let m = load(&s).unwrap();
    assert!(matches!(&m.warnings()[0], ModelWarning::TriangleInequality { link, .. } if link == "l2"));
    assert!(m.warnings()[0].to_string().contains("l2"));
    let e = Model::from_urdf_str_with(&s, LoadOptions { strict: true, ..Default::default() }).unwrap_err();
    assert!(matches!(&e, RbdError::TriangleInequality { link, .. } if link == "l2"), "{e}");
}

#[test]
fn non_finite_values_are_errors() {
    let bad = GOOD_INERTIAL.replace(r#"izz="0.001""#, r#"izz="nan""#);
    let e = load(&chain("revolute", "", &bad)).unwrap_err();
    assert!(matches!(&e, RbdError::InvalidValue { element: "link", name, .. } if name == "l2"), "{e}");
    let s = chain("revolute", "", GOOD_INERTIAL)
        .replace(r#"<origin xyz="0 0 0.3"/>"#, r#"<origin xyz="0 inf 0.3"/>"#);
    let e = load(&s).unwrap_err();
    assert!(matches!(&e, RbdError::InvalidValue { element: "joint", name, .. } if name == "j2"), "{e}");
}

#[test]
fn zero_axis_and_inverted_limits_name_the_joint() {
    let s = chain("revolute", "", GOOD_INERTIAL).replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let e = load(&s).unwrap_err();
    assert!(
        matches!(&e, RbdError::InvalidValue { name, what, .. } if name == "j2" && what.contains("axis")),
        "{e}"
    );
    let s = chain("revolute", "", GOOD_INERTIAL).replace(
        r#"lower="-1" upper="1" effort="10" velocity="1"/><"#,
        r#"lower="1" upper="-1" effort="10" velocity="1"/><"#,
    );
    let e = load(&s).unwrap_err();
    assert!(
        matches!(&e, RbdError::InvalidValue { name, what, .. } if name == "j1" && what.contains("lower")),
        "{e}"
    );
}

#[test]
fn missing_limits_and_inertials_are_reported() {
    let s = chain("revolute", "", "").replace(
        r#"<axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>"#,
        "",
    );
    let m = load(&s).unwrap();
    let w: Vec<String> = m.warnings().iter().map(|w| w.to_string()).collect();
    assert!(
        m.warnings().iter().any(|w| matches!(w, ModelWarning::Massless { link } if link == "l2")),
        "{w:?}"
    );
    for which in ["position", "velocity", "effort"] {
        assert!(m.warnings().iter().any(|w| matches!(w, ModelWarning::MissingLimit { joint, which: x } if joint == "j2" && *x == which)), "{w:?}");
    }
    // missing <axis>: the URDF default (1, 0, 0)
    assert_eq!(m.bodies()[1].joint.axis, nalgebra::Vector3::x());
    assert_eq!(m.effort_limits()[1], f64::INFINITY);
    // a massless leaf makes M singular: ABA and the Cholesky path say which joint
    let mut ws = Workspace::new(&m);
    let z = DVector::zeros(2);
    let e = rbd::aba(&m, &mut ws, &z, &z, &z).unwrap_err();
    assert!(matches!(&e, RbdError::NotPositiveDefinite { joint, .. } if joint == "j2"), "{e}");
    let e = rbd::cholesky::forward_dynamics(&m, &mut ws, &z, &z, &z).unwrap_err();
    assert!(matches!(&e, RbdError::NotPositiveDefinite { joint, .. } if joint == "j2"), "{e}");
}

#[test]
fn topology_errors() {
    let base = chain("revolute", "", GOOD_INERTIAL);
    let cases = [
        (base.replace(r#"<child link="l2"/>"#, r#"<child link="l9"/>"#), "unknown child link 'l9'"),
        (base.replace(r#"<parent link="l1"/>"#, r#"<parent link="nope"/>"#), "unknown parent link 'nope'"),
        (
            base.replace(r#"<link name="base"/>"#, r#"<link name="base"/><link name="orphan"/>"#),
            "several root links",
        ),
        (base.replace(r#"name="j2""#, r#"name="j1""#), "duplicate joint name 'j1'"),
        (base.replace(r#"<link name="l2">"#, r#"<link name="l1">"#), "duplicate link name 'l1'"),
        (base.replace(r#"<child link="l2"/>"#, r#"<child link="l1"/>"#), "child of two joints"),
        (
            base.replace(
                r#"<parent link="base"/><child link="l1"/>"#,
                r#"<parent link="l2"/><child link="l1"/>"#,
            ),
            "cycle",
        ),
    ];
    for (s, expect) in cases {
        let e = load(&s).unwrap_err();
        assert!(
            matches!(e, RbdError::Topology { .. }) && e.to_string().contains(expect),
            "expected '{expect}', got: {e}"
        );
    }
}

#[test]
fn algorithm_inputs_are_validated() {
    let m = load(&chain("revolute", "", GOOD_INERTIAL)).unwrap();
    let mut ws = Workspace::new(&m);
    let (ok, short) = (DVector::zeros(2), DVector::zeros(3));
    let e = rbd::rnea(&m, &mut ws, &ok, &short, &ok).unwrap_err();
    assert!(matches!(e, RbdError::DimensionMismatch { what: "qd", expected: 2, got: 3 }), "{e}");
    let nan = DVector::from_vec(vec![0.0, f64::NAN]);
    let e = rbd::crba(&m, &mut ws, &nan).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { what: "q", index: 1, .. }), "{e}");
    let inf = DVector::from_vec(vec![f64::INFINITY, 0.0]);
    let e = rbd::aba(&m, &mut ws, &ok, &ok, &inf).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { what: "tau", index: 0, .. }), "{e}");
    let e = rbd::frame_jacobian(&m, &mut ws, &ok, FrameId(99)).unwrap_err();
    assert!(matches!(e, RbdError::FrameIdOutOfRange { id: 99, .. }), "{e}");
    assert!(matches!(m.frame_id("nope").unwrap_err(), RbdError::UnknownFrame { name, .. } if name == "nope"));
    let e = rbd::rnea_with_external_forces(&m, &mut ws, &ok, &ok, &ok, &[rbd::Force::zero()]).unwrap_err();
    assert!(matches!(e, RbdError::DimensionMismatch { what: "f_ext", expected: 2, got: 1 }), "{e}");
    let mut bad_b = DVector::zeros(1);
    rbd::crba(&m, &mut ws, &ok).unwrap();
    rbd::cholesky::factor(&m, &mut ws).unwrap();
    assert!(matches!(
        rbd::cholesky::solve(&m, &ws, &mut bad_b).unwrap_err(),
        RbdError::DimensionMismatch { what: "b", .. }
    ));
    // a workspace of another model
    let other = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    let mut ws_other = Workspace::new(&other);
    let e = rbd::crba(&m, &mut ws_other, &ok).unwrap_err();
    assert!(matches!(e, RbdError::WorkspaceMismatch { ws_nv: 7, nv: 2, .. }), "{e}");
}

#[test]
fn model_edits_are_validated() {
    let mut m = load(&chain("revolute", "", GOOD_INERTIAL)).unwrap();
    let e = m.add_frame("l1", "l2", Se3::identity()).unwrap_err();
    assert!(matches!(e, RbdError::DuplicateFrame { name } if name == "l1"));
    let e = m.add_frame("tool", "missing", Se3::identity()).unwrap_err();
    assert!(matches!(e, RbdError::UnknownFrame { name, .. } if name == "missing"));
    let e = m.reduced(&["j7"], &[0.0]).unwrap_err();
    assert!(
        matches!(&e, RbdError::UnknownJoint { name, known } if name == "j7" && known.contains("j1")),
        "{e}"
    );
    let e = m.reduced(&["j1"], &[0.0, 1.0]).unwrap_err();
    assert!(matches!(e, RbdError::DimensionMismatch { .. }));
    let e = m.reduced(&["j1"], &[f64::NAN]).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { .. }));
    let e = m.set_gravity(nalgebra::Vector3::new(0.0, f64::NAN, 0.0)).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { what: "gravity", index: 1, .. }));
    // a workspace built before add_frame is rejected
    let ws_before = Workspace::new(&m);
    m.add_frame("tool", "l2", Se3::identity()).unwrap();
    let mut ws_before = ws_before;
    let e = rbd::forward_kinematics(&m, &mut ws_before, &DVector::zeros(2)).unwrap_err();
    assert!(matches!(e, RbdError::WorkspaceMismatch { .. }), "{e}");
}
