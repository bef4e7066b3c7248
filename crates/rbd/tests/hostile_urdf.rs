//! Hostile URDF inputs (issue "Reliability II"): each gives its exact typed, one-line error,
//! on a thread with a 2 MB stack (where 4,000 levels of recursion would overflow), and never a
//! panic, an abort or a silent default.

use rbd::limits::MAX_URDF_DEPTH;
use rbd::{Model, RbdError};

const ROBOT: &str = r#"<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
</robot>"#;

/// `f` on a thread with a 2 MB stack: a stack overflow aborts the test binary (a failure).
fn small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new().stack_size(2 << 20).spawn(f).unwrap().join().unwrap()
}

fn load(text: String) -> Result<Model, RbdError> {
    small_stack(move || Model::from_urdf_str(&text))
}

/// The error, checked to be one line.
fn error(text: String) -> RbdError {
    let e = load(text).expect_err("loaded");
    assert!(!e.to_string().contains('\n'), "{e}");
    e
}

/// `prefix`, then 20,000 nested elements inside the robot.
fn deep_after(prefix: &str) -> String {
    let n = 20_000;
    format!("{prefix}\n<robot name=\"x\"><link name=\"a\"/>{}{}</robot>", "<a>".repeat(n), "</a>".repeat(n))
}

#[test]
fn a_doctype_cannot_hide_deep_nesting() {
    for subset in [
        "<!DOCTYPE robot [ <!-- [ --> ]>",
        "<!DOCTYPE robot [ <!-- ] --> ]>",
        "<!DOCTYPE robot [ <?x [ ?> ]>",
        "<!DOCTYPE robot [ <!ENTITY e \"[\"> ]>",
        "<!DOCTYPE robot [ <!ENTITY e '\"]'> ]>",
        "<!DOCTYPE robot [ <!ATTLIST a b CDATA \"]>\"> ]>",
        "<!DOCTYPE robot SYSTEM \"x>[\">",
        "<!DOCTYPE robot>",
    ] {
        let e = error(deep_after(subset));
        assert!(matches!(e, RbdError::UrdfDoctype { line: 1 }), "{subset}: {e:?}");
        assert_eq!(
            e.to_string(),
            "URDF line 1: <!DOCTYPE …> is not accepted (a URDF needs no DTD or entity declarations)"
        );
    }
    // the nesting alone, on the same small stack
    let e = error(deep_after(""));
    assert!(matches!(e, RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, line: 2 }), "{e:?}");
}

#[test]
fn comments_pis_and_cdata_cannot_hide_deep_nesting() {
    for prefix in ["<!-- [ ' \" -->", "<?x [ ?>", "<?xml version=\"1.0\"?>", "<![CDATA[ ]]>"] {
        let e = error(deep_after(prefix));
        assert!(matches!(e, RbdError::UrdfTooDeep { limit: MAX_URDF_DEPTH, .. }), "{prefix}: {e:?}");
    }
    // RustyXML (urdf-rs's parser) ends a processing instruction at the first '>' after any '?':
    // `<?x ? > <a>… ?>` would be elements to it and one instruction to quick-xml — refused
    let e = error(format!(
        "<robot name=\"x\"><?x ? > {}{} ?></robot>",
        "<a>".repeat(20_000),
        "</a>".repeat(20_000)
    ));
    assert!(matches!(&e, RbdError::Urdf { message } if message.contains("processing instruction")), "{e:?}");
    // an entity reference is no declaration: undefined ones are the parser's error
    let e = error(ROBOT.replace("name=\"arm\"", "name=\"&e;\""));
    assert!(matches!(e, RbdError::Urdf { .. }), "{e:?}");
    // comments, CDATA and instructions inside a robot still load
    let s = ROBOT
        .replace("<link name=\"base\"/>", "<link name=\"base\"/><!-- <a> [ --><![CDATA[<a>]]><?pi <a> ?>");
    assert_eq!(load(s).unwrap().nv(), 1);
}

#[test]
fn a_nul_byte_is_refused() {
    let e = error(ROBOT.replace("name=\"arm\"", "name=\"ar\0m\""));
    assert!(matches!(e, RbdError::UrdfNul { line: 3, .. }), "{e:?}");
    assert!(e.to_string().starts_with("URDF contains a NUL byte (line 3,"), "{e}");
}

#[test]
fn non_finite_and_zero_quaternions_are_errors_naming_the_element() {
    for (q, what) in [
        ("nan 0 0 1", "origin quat_xyzw=\"nan 0 0 1\" is not finite"),
        ("0 0 inf 1", "origin quat_xyzw=\"0 0 inf 1\" is not finite"),
        ("0 0 0 0", "origin quat_xyzw=\"0 0 0 0\" has length 0"),
        ("1e300 0 0 1e300", "origin quat_xyzw=\"1e300 0 0 1e300\" has length 1.4142135623730952e300"),
    ] {
        let s = ROBOT
            .replace("<robot name=\"r\">", "<robot name=\"r\" version=\"1.1\">")
            .replace("<origin xyz=\"0 0 0\"/>", &format!("<origin xyz=\"0 0 0\" quat_xyzw=\"{q}\"/>"));
        let e = error(s);
        assert!(matches!(&e, RbdError::InvalidValue { element: "joint", name, .. } if name == "j"), "{e:?}");
        assert!(e.to_string().starts_with(&format!("joint 'j': {what}")), "{e}");
        // in a link's inertial origin: names the link
        let s = ROBOT
            .replace("<origin xyz=\"0 0 0.1\"/>", &format!("<origin xyz=\"0 0 0.1\" quat_xyzw=\"{q}\"/>"));
        let e = error(s);
        assert!(matches!(&e, RbdError::InvalidValue { element: "link", name, .. } if name == "arm"), "{e:?}");
    }
    // a unit and a non-unit (normalised) quaternion load
    for q in ["0 0 0 1", "0 0 0 2"] {
        let s = ROBOT
            .replace("<robot name=\"r\">", "<robot name=\"r\" version=\"1.1\">")
            .replace("<origin xyz=\"0 0 0\"/>", &format!("<origin xyz=\"0 0 0\" quat_xyzw=\"{q}\"/>"));
        load(s).unwrap();
    }
}

#[test]
fn infinite_limits_are_errors_naming_joint_and_value() {
    for (limit, what) in [
        (r#"lower="-inf" upper="1" effort="10" velocity="1""#, r#"limit lower="-inf" is infinite"#),
        (r#"lower="-1" upper="inf" effort="10" velocity="1""#, r#"limit upper="inf" is infinite"#),
        (r#"lower="-1" upper="1e400" effort="10" velocity="1""#, r#"limit upper="1e400" is infinite"#),
        (
            r#"lower="-1" upper="1" effort="10" velocity="Infinity""#,
            r#"limit velocity="Infinity" is infinite"#,
        ),
        (r#"lower="-1" upper="1" effort="-inf" velocity="1""#, r#"limit effort="-inf" is infinite"#),
    ] {
        for version in ["1.0", "1.2"] {
            let s = ROBOT
                .replace("<robot name=\"r\">", &format!("<robot name=\"r\" version=\"{version}\">"))
                .replace(r#"lower="-1" upper="1" effort="10" velocity="1""#, limit);
            let e = error(s);
            assert!(
                matches!(&e, RbdError::InvalidValue { element: "joint", name, .. } if name == "j"),
                "{e:?}"
            );
            assert!(e.to_string().starts_with(&format!("joint 'j': {what}")), "{version}: {e}");
        }
    }
}

#[test]
fn a_joint_locked_twice_is_an_error_naming_it() {
    let m = Model::from_urdf_str(ROBOT).unwrap();
    let e = m.reduced(&["j", "j"], &[0.1, 0.2]).unwrap_err();
    assert!(matches!(&e, RbdError::InvalidValue { element: "joint", name, .. } if name == "j"), "{e:?}");
    assert_eq!(e.to_string(), "joint 'j': locked twice (at 0.1 and at 0.2): lock each joint once");
    assert_eq!(m.reduced(&["j"], &[0.1]).unwrap().nv(), 0);
}

#[test]
fn devices_and_folders_are_refused_as_urdf_files() {
    for (p, what) in [("/dev/zero", "device"), ("/dev/urandom", "device"), ("/", "folder")] {
        if !std::path::Path::new(p).exists() {
            continue;
        }
        let e = small_stack(move || Model::from_urdf_file(p)).unwrap_err();
        assert!(
            matches!(&e, RbdError::Read(hfic_io::ReadError::NotAFile { what: w, .. }) if *w == what),
            "{p}: {e:?}"
        );
        assert_eq!(e.to_string(), format!("{p} is a {what}, not a regular URDF file"));
    }
    let e = Model::from_urdf_file("/nonexistent/robot.urdf").unwrap_err();
    assert!(matches!(&e, RbdError::Io { path, .. } if path == "/nonexistent/robot.urdf"), "{e:?}");
}

#[test]
fn a_hundred_thousand_roots_are_listed_on_one_short_line() {
    let links: String = (0..100_000).map(|i| format!("<link name=\"l{i}\"/>")).collect();
    let e = error(format!("<robot name=\"x\">{links}</robot>"));
    assert!(matches!(e, RbdError::Topology { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with("URDF kinematic tree: several root links (100000; a tree has one): l0, l1,"),
        "{msg:.200}"
    );
    assert!(msg.ends_with("l19, … and 99980 more") && msg.len() < 300, "{msg:.300}");
}
