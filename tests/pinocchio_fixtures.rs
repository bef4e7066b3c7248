//! rbd against Pinocchio: every field of every committed oracle fixture within 1e-9 relative
//! (the oracle's measure, max|err| / (1 + max|ref|)). Fixtures: `scripts/gen_fixtures.py`.

use std::path::Path;

use hfic::conformance::{self, FIELDS};
use hfic::rbd::Model;

const TOL: f64 = 1e-9;

fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn every_fixture_agrees_with_pinocchio() {
    let reports = conformance::check_manifest(Path::new(env!("CARGO_MANIFEST_DIR"))).unwrap();
    assert!(reports.len() >= 10, "manifest lists {} fixtures", reports.len());
    for r in &reports {
        assert!(r.samples >= 8, "{}: only {} samples", r.name, r.samples);
        assert_eq!(r.worst.len(), FIELDS.len());
        for (field, worst, scaled) in &r.worst {
            assert!(*worst <= TOL, "{}: {field} differs from Pinocchio by {worst:e} (relative)", r.name);
            assert!(*scaled <= TOL, "{}: {field} differs from Pinocchio by {scaled:e} (scale-free)", r.name);
        }
    }
    println!("{}", conformance::report_table(&reports));
}

#[test]
fn a_perturbed_model_is_caught() {
    // the comparison must be able to fail: move the LWR tool tip by 1 µm
    let text = std::fs::read_to_string(root("tests/fixtures/lwr4plus.json")).unwrap();
    let input = conformance::read_oracle(&text).unwrap();
    let urdf = std::fs::read_to_string(root("models/lwr4plus.urdf")).unwrap();
    let mut model = Model::from_urdf_str(&urdf).unwrap();
    let offset = hfic::rbd::Se3::from_xyz_rpy([0.0, 0.0, 1e-6], [0.0; 3]);
    model.add_frame("tip_moved", "lwr_tool_tip", offset).unwrap();
    let out = conformance::dump(&model, "tip_moved", &input).unwrap();
    let (e, _) =
        conformance::relative_errors(&out["samples"][0]["tip_pos"], &input.doc["samples"][0]["tip_pos"])
            .unwrap();
    assert!(e > TOL, "a 1 µm change must exceed the tolerance: {e:e}");
}

#[test]
fn joint_name_mismatch_is_an_error() {
    let text = std::fs::read_to_string(root("tests/fixtures/lwr4plus.json")).unwrap();
    let input = conformance::read_oracle(&text.replace("lwr_a6_joint", "wrist_roll")).unwrap();
    let model = Model::from_urdf_file(root("models/lwr4plus.urdf")).unwrap();
    let e = conformance::dump(&model, "lwr_tool_tip", &input).unwrap_err();
    assert!(
        matches!(e, conformance::ConformanceError::JointNames(ref m) if m.contains("wrist_roll") && m.contains("lwr_a6_joint")),
        "{e}"
    );
    assert!(conformance::read_oracle("{\"samples\": [{\"q\": [1]}]}").is_err());
    assert!(conformance::read_oracle("not json").is_err());
    let e =
        conformance::dump(&model, "no_such_frame", &conformance::read_oracle(&text).unwrap()).unwrap_err();
    assert!(e.to_string().contains("no_such_frame"), "{e}");
}
