//! The reproducers of issue 12 (rbd half): each extreme input gives its exact typed error, fast,
//! and never an abort, a panic or `Ok` with a non-finite value.

mod common;

use std::time::{Duration, Instant};

use nalgebra::{DVector, Matrix3, Vector3};
use rbd::limits::{MAX_DENSE_NV, MAX_URDF_BYTES, MAX_URDF_DEPTH};
use rbd::{Force, Model, RbdError, Se3, Workspace};

/// A one-joint robot with the pieces the tests vary.
fn one_joint(com: &str, mass: &str, inertia: &str, origin: &str, axis: &str, limit: &str) -> String {
    format!(
        r#"<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="{com}"/><mass value="{mass}"/>
    <inertia ixx="{inertia}" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="{origin}"/>
    <axis xyz="{axis}"/><limit {limit}/></joint>
</robot>"#
    )
}

const LIMIT: &str = r#"lower="-1" upper="1" effort="10" velocity="1""#;

fn ok_robot() -> String {
    one_joint("0 0 0.1", "1", "0.01", "0 0 0", "0 1 0", LIMIT)
}

fn nested(levels: usize) -> String {
    let mut s = String::from(r#"<robot name="x"><link name="a"/>"#);
    s.push_str(&"<foo>".repeat(levels));
    s.push_str(&"</foo>".repeat(levels));
    s.push_str("</robot>");
    s
}

#[test]
fn deep_nesting_is_refused_before_the_parser() {
    for levels in [16_000, 100_000] {
        let t = Instant::now();
        let e = Model::from_urdf_str(&nested(levels)).unwrap_err();
        assert!(matches!(e, RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, line: 1 }), "{e:?}");
        assert!(t.elapsed() < Duration::from_secs(1), "{levels} levels took {:?}", t.elapsed());
    }
    // right at the limit the parser runs (on the 2 MB test thread) and the unknown elements are ignored
    let e = Model::from_urdf_str(&nested(MAX_URDF_DEPTH - 1));
    assert!(!matches!(e, Err(RbdError::UrdfTooDeep { .. })), "{e:?}");
    assert!(e.to_string_lossy().is_empty() || !e.to_string_lossy().contains("deeper"));
}

trait Lossy {
    fn to_string_lossy(&self) -> String;
}
impl<T> Lossy for Result<T, RbdError> {
    fn to_string_lossy(&self) -> String {
        self.as_ref().err().map(|e| e.to_string()).unwrap_or_default()
    }
}

#[test]
fn depth_is_counted_past_comments_cdata_declarations_and_quotes() {
    let deep = MAX_URDF_DEPTH + 10;
    // none of these open an element: a robot wrapped in them loads
    let fillers = [
        "<!-- <a><a><a> -->".repeat(deep),
        "<![CDATA[<a><b><c>]]>".repeat(deep),
        "<?pi <a> ?>".repeat(deep),
        "<empty/>".repeat(deep),
        r#"<empty attr="x>y" other='<a>'/>"#.repeat(deep),
        r#"<empty attr="a/"/>"#.repeat(deep),
    ];
    for f in fillers {
        let s = ok_robot().replace(r#"<link name="base"/>"#, &format!(r#"<link name="base"/>{f}"#));
        let m = Model::from_urdf_str(&s).unwrap_or_else(|e| panic!("{f:.40}: {e}"));
        assert_eq!(m.nv(), 1);
    }
    // a DOCTYPE is refused (a URDF needs none; see tests/hostile_urdf.rs)
    let s = format!("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [ <!ENTITY e \"<a>\"> ]>\n{}", ok_robot());
    let e = Model::from_urdf_str(&s).unwrap_err();
    assert!(matches!(e, RbdError::UrdfDoctype { line: 2 }), "{e:?}");
    // a quoted '>' does not close a start tag early (so '/' before it does not make it self-closing)
    let s = nested(0).replace("<link name=\"a\"/>", &r#"<a x="/>">"#.repeat(deep));
    let e = Model::from_urdf_str(&s).unwrap_err();
    assert!(matches!(e, RbdError::UrdfTooDeep { .. }), "{e:?}");
    // the line of the offending element
    let s = format!("<robot name=\"x\">\n{}", "<foo>\n".repeat(deep));
    let e = Model::from_urdf_str(&s).unwrap_err();
    assert!(matches!(e, RbdError::UrdfTooDeep { line, .. } if line == MAX_URDF_DEPTH + 1), "{e:?}");
}

#[test]
fn oversized_text_is_refused() {
    let s = format!("{}<!--{}-->", ok_robot(), " ".repeat(MAX_URDF_BYTES));
    let e = Model::from_urdf_str(&s).unwrap_err();
    assert!(matches!(e, RbdError::UrdfTooLarge { limit: MAX_URDF_BYTES, .. }), "{e:?}");
    // a file is not read past the limit
    let path = std::env::temp_dir().join(format!("rbd_too_large_{}.urdf", std::process::id()));
    std::fs::write(&path, &s).unwrap();
    let e = Model::from_urdf_file(&path).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(
        matches!(&e, RbdError::Read(hfic_io::ReadError::TooLarge { bytes, limit, .. })
            if *bytes == s.len() as u64 && *limit == MAX_URDF_BYTES as u64),
        "{e:?}"
    );
}

fn out_of_range(s: &str) -> (&'static str, String, &'static str, f64) {
    match Model::from_urdf_str(s) {
        Err(RbdError::OutOfRange { element, name, quantity, value, .. }) => (element, name, quantity, value),
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn extreme_parameters_are_out_of_range_errors_naming_the_element() {
    let (e, n, q, v) = out_of_range(&one_joint("0 0 1e160", "1", "0.01", "0 0 0", "0 1 0", LIMIT));
    assert_eq!((e, n.as_str(), q, v), ("link", "arm", "CoM offset [m]", 1e160));
    let (e, n, q, v) = out_of_range(&one_joint("0 0 0.1", "1", "0.01", "1e300 0 0", "0 1 0", LIMIT));
    assert_eq!((e, n.as_str(), q, v), ("joint", "j", "origin xyz [m]", 1e300));
    let (e, n, q, v) = out_of_range(&one_joint("0 0 0.1", "1.7e308", "0.01", "0 0 0", "0 1 0", LIMIT));
    assert_eq!((e, n.as_str(), q, v), ("link", "arm", "mass [kg]", 1.7e308));
    // 1.8e308 reads as +inf: the non-finite error
    let e =
        Model::from_urdf_str(&one_joint("0 0 0.1", "1.8e308", "0.01", "0 0 0", "0 1 0", LIMIT)).unwrap_err();
    assert!(
        matches!(&e, RbdError::InvalidValue { name, what, .. } if name == "arm" && what.contains("not finite")),
        "{e}"
    );
    let (e, n, q, v) = out_of_range(&one_joint("0 0 0.1", "1", "1e-320", "0 0 0", "0 1 0", LIMIT));
    assert_eq!((e, n.as_str(), q), ("link", "arm", "inertia entry [kg m²]"));
    assert!(v.is_subnormal());
    let (_, _, q, v) = out_of_range(&one_joint("0 0 0.1", "1e-320", "0.01", "0 0 0", "0 1 0", LIMIT));
    assert_eq!(q, "mass [kg]");
    assert!(v.is_subnormal());
    let (_, _, q, v) = out_of_range(&one_joint("0 0 0.1", "1", "1e13", "0 0 0", "0 1 0", LIMIT));
    assert_eq!((q, v), ("inertia entry [kg m²]", 1e13));
    // the message prints the value in scientific notation, not 300 digits
    let e =
        Model::from_urdf_str(&one_joint("0 0 0.1", "1", "0.01", "1e300 0 0", "0 1 0", LIMIT)).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("1e300") && msg.len() < 200, "{msg}");
}

#[test]
fn huge_axis_is_normalised_not_zeroed() {
    let m =
        Model::from_urdf_str(&one_joint("0 0 0.1", "1", "0.01", "0 0 0", "1e300 1e300 0", LIMIT)).unwrap();
    let a = m.bodies()[0].joint.axis;
    let r = std::f64::consts::FRAC_1_SQRT_2;
    assert!((a - Vector3::new(r, r, 0.0)).amax() < 1e-15, "{a:?}");
    for axis in ["0 0 0", "0 0 1e-13"] {
        let e = Model::from_urdf_str(&one_joint("0 0 0.1", "1", "0.01", "0 0 0", axis, LIMIT)).unwrap_err();
        assert!(
            matches!(&e, RbdError::InvalidValue { name, what, .. } if name == "j" && what.contains("axis")),
            "{e}"
        );
    }
}

fn invalid_joint_limit(limit: &str) -> String {
    match Model::from_urdf_str(&one_joint("0 0 0.1", "1", "0.01", "0 0 0", "0 1 0", limit)) {
        Err(RbdError::InvalidValue { element: "joint", name, what }) if name == "j" => what,
        other => panic!("{limit}: {other:?}"),
    }
}

#[test]
fn limit_messages_say_what_is_wrong() {
    let what = invalid_joint_limit(r#"lower="1" upper="1" effort="10" velocity="1""#);
    assert!(what.contains("lower = upper = 1") && what.contains("fixed"), "{what}");
    let what = invalid_joint_limit(r#"lower="2" upper="1" effort="10" velocity="1""#);
    assert!(what.contains("lower 2 > upper 1") && what.contains("must be < upper"), "{what}");
    let what = invalid_joint_limit(r#"lower="-1" upper="1" effort="-10" velocity="1""#);
    assert!(what.contains("effort") && what.contains("-10") && what.contains("negative"), "{what}");
    let what = invalid_joint_limit(r#"lower="-1" upper="1" effort="10" velocity="-1""#);
    assert!(what.contains("velocity") && what.contains("negative"), "{what}");
    let what = invalid_joint_limit(r#"lower="-1e300" upper="-2e300" effort="10" velocity="1""#);
    assert!(what.contains("-1e300") && what.len() < 120, "{what}");
}

#[test]
fn empty_robot_says_no_links() {
    let e = Model::from_urdf_str(r#"<robot name="x"/>"#).unwrap_err();
    assert!(matches!(&e, RbdError::Topology { message } if message.contains("no links")), "{e}");
}

#[test]
fn unknown_frame_lists_the_frames() {
    let mut m = Model::from_urdf_str(&ok_robot()).unwrap();
    let e = m.frame_id("tool").unwrap_err();
    assert!(
        matches!(&e, RbdError::UnknownFrame { name, known } if name == "tool" && known == "base, arm, j"),
        "{e}"
    );
    assert!(e.to_string().contains("base, arm, j"), "{e}");
    for k in 0..30 {
        m.add_frame(&format!("f{k}"), "arm", Se3::identity()).unwrap();
    }
    let RbdError::UnknownFrame { known, .. } = m.frame_id("tool").unwrap_err() else { panic!() };
    assert!(known.ends_with("… and 13 more") && !known.contains("f29"), "{known}");
}

#[test]
fn setters_refuse_out_of_range_values() {
    let mut m = Model::from_urdf_str(&ok_robot()).unwrap();
    let e = m.set_gravity(Vector3::new(0.0, 0.0, 1e308)).unwrap_err();
    assert!(matches!(e, RbdError::OutOfRange { element: "model", value: 1e308, .. }), "{e:?}");
    for f in [1e-320, 0.0, -1.0, f64::NAN, 1e7] {
        let e = m.with_inertia_scale(f).unwrap_err();
        assert!(matches!(e, RbdError::OutOfRange { quantity: "inertia scale", .. }), "{f}: {e:?}");
    }
    m.with_inertia_scale(1.1).unwrap();
    let mut nan = Se3::identity();
    nan.rotation[(0, 1)] = f64::NAN;
    let e = m.add_frame("t", "arm", nan).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { what: "frame offset rotation", .. }), "{e:?}");
    let skewed = Se3 {
        rotation: Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::zeros(),
    };
    let e = m.add_frame("t", "arm", skewed).unwrap_err();
    assert!(matches!(e, RbdError::NotARotation { .. }), "{e:?}");
    let mirror = Se3 {
        rotation: Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)),
        translation: Vector3::zeros(),
    };
    let e = m.add_frame("t", "arm", mirror).unwrap_err();
    assert!(matches!(e, RbdError::NotARotation { det, .. } if det == -1.0), "{e:?}");
    let far = Se3 { rotation: Matrix3::identity(), translation: Vector3::new(0.0, 2e6, 0.0) };
    let e = m.add_frame("t", "arm", far).unwrap_err();
    assert!(matches!(e, RbdError::OutOfRange { element: "frame", value: 2e6, .. }), "{e:?}");
    let ok = Se3::from_xyz_rpy([0.0, 0.0, 0.1], [0.3, -0.2, 1.0]);
    m.add_frame("t", "arm", ok).unwrap();
    let e = m.reduced(&["j"], &[1e300]).unwrap_err();
    assert!(matches!(e, RbdError::OutOfRange { quantity: "locked joint value", .. }), "{e:?}");
}

/// Every algorithm at a state whose finite inputs overflow: the typed error, never Ok(NaN).
#[test]
fn overflowing_states_are_overflow_errors() {
    let model = Model::from_urdf_file(common::repo("models/lwr4plus.urdf")).unwrap();
    let n = model.nv();
    let mut ws = Workspace::new(&model);
    let q = DVector::from_element(n, 0.3);
    let huge = DVector::from_element(n, 1e155);
    let z = DVector::zeros(n);
    let tool = rbd::FrameId(model.frames().len() - 1);
    let is_overflow = |r: Result<(), RbdError>, what: &str| match r {
        Err(RbdError::Overflow { .. }) => {}
        other => panic!("{what}: expected Overflow, got {other:?}"),
    };
    is_overflow(rbd::rnea(&model, &mut ws, &q, &huge, &z).map(|_| ()), "rnea");
    is_overflow(rbd::nonlinear_effects(&model, &mut ws, &q, &huge).map(|_| ()), "nle");
    is_overflow(rbd::aba(&model, &mut ws, &q, &huge, &z).map(|_| ()), "aba");
    is_overflow(rbd::cholesky::forward_dynamics(&model, &mut ws, &q, &huge, &z).map(|_| ()), "fd");
    is_overflow(rbd::kinetic_energy(&model, &mut ws, &q, &huge).map(|_| ()), "energy");
    is_overflow(rbd::frame_jdot_qd(&model, &mut ws, &q, &huge, tool).map(|_| ()), "jdot_qd");
    is_overflow(rbd::frame_motion(&model, &mut ws, &q, &huge, tool).map(|_| ()), "frame_motion");
    // C is linear in q̇: at 1e155 it is large but correct
    assert!(rbd::coriolis_matrix(&model, &mut ws, &q, &huge).unwrap().iter().all(|x| x.is_finite()));
    is_overflow(rbd::compute_all_terms(&model, &mut ws, &q, &huge), "compute_all_terms");
    assert!(!rbd::terms::terms_computed(&ws), "a failed pass leaves no stage computed");
    is_overflow(rbd::rnea(&model, &mut ws, &q, &z, &DVector::from_element(n, 1e308)).map(|_| ()), "rnea qdd");
    is_overflow(
        rbd::aba(&model, &mut ws, &q, &z, &DVector::from_element(n, f64::MAX)).map(|_| ()),
        "aba tau",
    );
    let f_ext = vec![Force::new(Vector3::new(1e308, 1e308, 0.0), Vector3::new(1e308, 0.0, 1e308)); n];
    is_overflow(rbd::rnea_with_external_forces(&model, &mut ws, &q, &z, &z, &f_ext).map(|_| ()), "f_ext");
    // cholesky::solve: no factor → NotComputed; with one, an overflowing right-hand side → Overflow
    let mut fresh = Workspace::new(&model);
    let mut b = DVector::from_element(n, 1.0);
    assert!(matches!(rbd::cholesky::solve(&model, &fresh, &mut b), Err(RbdError::NotComputed { .. })));
    rbd::crba(&model, &mut fresh, &q).unwrap();
    rbd::cholesky::factor(&model, &mut fresh).unwrap();
    let mut b = DVector::from_element(n, f64::MAX);
    is_overflow(rbd::cholesky::solve(&model, &fresh, &mut b), "solve");
    // and the ordinary state still works afterwards
    let tau = rbd::rnea(&model, &mut ws, &q, &z, &z).unwrap();
    assert!(tau.iter().all(|x| x.is_finite()));
}

#[test]
fn tiny_inertias_overflow_instead_of_returning_nan() {
    // normal but tiny: loads; ABA divides by an articulated inertia of ~1e-300
    let s = one_joint("0 0 0", "0", "1e-300", "0 0 0", "1 0 0", LIMIT);
    let m = Model::from_urdf_str(&s).unwrap();
    let mut ws = Workspace::new(&m);
    let one = DVector::from_element(1, 1.0);
    // q̈ = τ / 1e-300 = 1e300 is the correct (finite) answer; τ = 1e10 overflows it
    assert_eq!(rbd::aba(&m, &mut ws, &one, &one, &one).unwrap()[0], 1.0 / 1e-300);
    let e = rbd::aba(&m, &mut ws, &one, &one, &DVector::from_element(1, 1e10)).unwrap_err();
    assert!(matches!(e, RbdError::Overflow { .. }), "{e:?}");
    let e = rbd::cholesky::forward_dynamics(&m, &mut ws, &one, &one, &DVector::from_element(1, 1e10))
        .unwrap_err();
    assert!(matches!(e, RbdError::Overflow { .. }), "{e:?}");
    // the subnormal-free bound keeps 1/pivot finite: M⁻¹ = 1e300
    assert!(rbd::mass_matrix_inverse(&m, &mut ws, &one).unwrap()[(0, 0)].is_finite());
}

#[test]
fn workspace_try_new_bounds_the_dense_buffers() {
    let m = Model::from_urdf_str(&ok_robot()).unwrap();
    assert!(Workspace::try_new(&m).is_ok());
    let big = chain_urdf(MAX_DENSE_NV + 1, false);
    let m = Model::from_urdf_str(&big).unwrap();
    let e = Workspace::try_new(&m).unwrap_err();
    assert!(
        matches!(e, RbdError::ModelTooLarge { nv, limit: MAX_DENSE_NV, .. } if nv == MAX_DENSE_NV + 1),
        "{e:?}"
    );
}

/// A chain (or a star: every joint on the root) of `n` revolute links.
fn chain_urdf(n: usize, star: bool) -> String {
    let mut s = String::from("<robot name=\"big\"><link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n",
            if star { 0 } else { i - 1 }
        ));
    }
    s.push_str("</robot>");
    s
}

#[test]
fn ten_thousand_links_load_in_near_linear_time() {
    // the bound of the issue is 0.5 s in release; the test profile is opt-level 2 with debug
    // assertions, so allow a margin (quadratic behaviour took > 5 s)
    for star in [false, true] {
        let s = chain_urdf(10_000, star);
        let t = Instant::now();
        let m = Model::from_urdf_str(&s).unwrap();
        let dt = t.elapsed();
        assert_eq!(m.nv(), 10_000);
        eprintln!("10,000-link {}: {dt:?}", if star { "star" } else { "chain" });
        assert!(dt < Duration::from_secs(2), "{dt:?}");
        // name lists in errors stay short
        let e = m.joint_index("nope").unwrap_err();
        assert!(
            matches!(&e, RbdError::UnknownJoint { known, .. } if known.ends_with("… and 9980 more")),
            "{e}"
        );
        let e = m.frame_id("nope").unwrap_err();
        assert!(e.to_string().len() < 300, "{e}");
    }
}
