//! `Model::with_link_inertia_error` against the same error written into the URDF and loaded
//! again (the loader's path, not the function's): one link's mass, inertia and CoM changed,
//! the fixed tool link merged into the flange body again.

mod common;

use common::{States, rel};
use nalgebra::Vector3;
use rbd::{Model, RbdError, Workspace};

fn lwr_text() -> String {
    std::fs::read_to_string(common::repo("models/lwr4plus.urdf")).unwrap()
}

/// M(q), RNEA and g(q) of `a` and `b` agree to `tol` at seeded states.
fn same_dynamics(a: &Model, b: &Model, tol: f64) {
    let (mut wa, mut wb) = (Workspace::new(a), Workspace::new(b));
    let mut st = States::new(77);
    for _ in 0..8 {
        let (q, qd, qdd) = (st.q(a), st.v(a.nv(), 1.5), st.v(a.nv(), 3.0));
        let ma = rbd::crba(a, &mut wa, &q).unwrap().clone();
        let mb = rbd::crba(b, &mut wb, &q).unwrap();
        assert!(rel(ma.as_slice(), mb.as_slice()) < tol, "M differs");
        let ta = rbd::rnea(a, &mut wa, &q, &qd, &qdd).unwrap().clone();
        let tb = rbd::rnea(b, &mut wb, &q, &qd, &qdd).unwrap();
        assert!(rel(ta.as_slice(), tb.as_slice()) < tol, "RNEA differs");
    }
}

#[test]
fn a_heavier_tool_is_the_urdf_with_the_heavier_tool() {
    let m = Model::from_urdf_str(&lwr_text()).unwrap();
    let heavy = m.with_link_inertia_error("lwr_tool_link", 2.0, Vector3::zeros()).unwrap();
    // the tool link's block of the URDF: mass 0.3 → 0.6, the inertia about its CoM × 2
    let text = lwr_text().replace(
        r#"<mass value="0.3"/>
      <inertia ixx="0.00048" iyy="0.00048" izz="0.00024""#,
        r#"<mass value="0.6"/>
      <inertia ixx="0.00096" iyy="0.00096" izz="0.00048""#,
    );
    assert_ne!(text, lwr_text(), "the URDF edit must hit the tool link");
    let reference = Model::from_urdf_str(&text).unwrap();
    same_dynamics(&heavy, &reference, 1e-13);
    assert!((heavy.total_mass() - m.total_mass() - 0.3).abs() < 1e-12);
    // and it differs from the exact model (the tool is merged into link 7's body, so a wrong
    // merge would leave M unchanged)
    let (mut wa, mut wb) = (Workspace::new(&m), Workspace::new(&heavy));
    let q = States::new(5).q(&m);
    let ma = rbd::crba(&m, &mut wa, &q).unwrap().clone();
    assert!(rel(ma.as_slice(), rbd::crba(&heavy, &mut wb, &q).unwrap().as_slice()) > 1e-4);
}

#[test]
fn a_moved_com_is_the_urdf_with_the_moved_com() {
    let m = Model::from_urdf_str(&lwr_text()).unwrap();
    let moved = m.with_link_inertia_error("lwr_link_4", 1.0, Vector3::new(0.0, 0.01, -0.02)).unwrap();
    let text = lwr_text().replace(
        r#"xyz="-0.0014648843 -4.61e-05 0.148580959""#,
        r#"xyz="-0.0014648843 0.0099539 0.128580959""#,
    );
    assert_ne!(text, lwr_text());
    let reference = Model::from_urdf_str(&text).unwrap();
    same_dynamics(&moved, &reference, 1e-12);
    let c = m.link_inertia("lwr_link_4").unwrap().com();
    let c2 = moved.link_inertia("lwr_link_4").unwrap().com();
    assert!((c2 - c - Vector3::new(0.0, 0.01, -0.02)).norm() < 1e-15);
}

#[test]
fn settings_carry_over_and_the_other_links_stay() {
    let mut m = Model::from_urdf_str(&lwr_text()).unwrap().with_armature(&[0.1; 7]).unwrap();
    m.set_gravity(Vector3::new(0.0, 1.0, -9.0)).unwrap();
    m.add_frame("pad", "lwr_tool_tip", rbd::Se3::from_xyz_rpy([0.0, 0.0, 0.01], [0.0; 3])).unwrap();
    let e = m.with_link_inertia_error("lwr_link_2", 1.2, Vector3::new(0.001, 0.0, 0.0)).unwrap();
    assert_eq!(e.armature().as_slice(), &[0.1; 7]);
    assert_eq!(e.gravity(), m.gravity());
    assert!(e.frame_id("pad").is_ok());
    assert_eq!(e.link_inertia("lwr_link_3").unwrap(), m.link_inertia("lwr_link_3").unwrap());
    assert!(
        (e.link_inertia("lwr_link_2").unwrap().mass / m.link_inertia("lwr_link_2").unwrap().mass - 1.2).abs()
            < 1e-15
    );
    // a controller that ignores the tool: mass 0, still a valid model (link 7 keeps its mass)
    let none = m.with_link_inertia_error("lwr_tool_link", 0.0, Vector3::zeros()).unwrap();
    assert!((m.total_mass() - none.total_mass() - 0.3).abs() < 1e-12);
}

#[test]
fn bad_link_errors_name_the_link_and_the_cause() {
    let m = Model::from_urdf_str(&lwr_text()).unwrap();
    let z = Vector3::zeros();
    match m.with_link_inertia_error("lwr_link_9", 1.0, z).unwrap_err() {
        RbdError::UnknownLink { name, known } => {
            assert_eq!(name, "lwr_link_9");
            assert!(known.contains("lwr_tool_link"), "{known}");
        }
        e => panic!("{e}"),
    }
    for s in [-0.1, f64::NAN, f64::INFINITY, 2e6] {
        let e = m.with_link_inertia_error("lwr_link_1", s, z).unwrap_err();
        assert!(matches!(e, RbdError::OutOfRange { .. } | RbdError::NonFinite { .. }), "{s}: {e}");
    }
    let e = m.with_link_inertia_error("lwr_link_1", 1.0, Vector3::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert!(matches!(e, RbdError::NonFinite { .. }), "{e}");
    let e = m.with_link_inertia_error("lwr_link_1", 1.0, Vector3::new(0.0, 0.0, 2e6)).unwrap_err();
    assert!(e.to_string().contains("lwr_link_1"), "{e}");
    // the tool tip is a massless link: a CoM offset there is refused, a scale is harmless
    let e = m.with_link_inertia_error("lwr_tool_tip", 1.0, Vector3::new(0.0, 0.0, 0.01)).unwrap_err();
    assert!(e.to_string().contains("lwr_tool_tip") && e.to_string().contains("no mass"), "{e}");
    assert!(m.with_link_inertia_error("lwr_tool_tip", 3.0, z).is_ok());
    assert!(matches!(m.link_inertia("nope").unwrap_err(), RbdError::UnknownLink { .. }));
}
