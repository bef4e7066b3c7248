//! rbd's joint armature against Pinocchio's `model.armature`: the LWR (`models/lwr4plus.urdf`)
//! with a nonzero armature at seeded states, M (crba), RNEA, ABA, M⁻¹ (both algorithms), g and
//! C within 1e-12 relative (max|err| / (1 + max|ref|)). Fixture:
//! `scripts/gen_armature_fixture.py` → `tests/fixtures/armature/lwr4plus_armature.json`.

use std::path::Path;

use hfic::rbd::{self, Model, Workspace};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

const TOL: f64 = 1e-12;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    e / (1.0 + b.iter().map(|y| y.abs()).fold(0.0, f64::max))
}

fn vector(v: &Value) -> DVector<f64> {
    DVector::from_iterator(
        v.as_array().unwrap().len(),
        v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()),
    )
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows = v.as_array().unwrap();
    let n = rows.len();
    DMatrix::from_fn(n, rows[0].as_array().unwrap().len(), |i, j| rows[i][j].as_f64().unwrap())
}

#[test]
fn armature_agrees_with_pinocchio() {
    let text =
        std::fs::read_to_string(root().join("tests/fixtures/armature/lwr4plus_armature.json")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let meta = &doc["meta"];
    let plain = Model::from_urdf_file(root().join(meta["urdf"].as_str().unwrap())).unwrap();
    let names: Vec<&str> =
        meta["joint_names"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    assert_eq!(plain.joint_names().collect::<Vec<_>>(), names, "joint order");
    let a = vector(&meta["armature"]);
    assert!(a.min() > 0.0);
    let model = plain.with_armature(a.as_slice()).unwrap();
    let mut ws = Workspace::new(&model);
    let samples = doc["samples"].as_array().unwrap();
    assert!(samples.len() >= 4);
    let mut worst = 0.0_f64;
    for (k, s) in samples.iter().enumerate() {
        let (q, qd, qdd, tau) = (vector(&s["q"]), vector(&s["qd"]), vector(&s["qdd"]), vector(&s["aba_tau"]));
        let mut check = |what: &str, got: &[f64], want: &DMatrix<f64>| {
            let e = rel(got, want.as_slice());
            worst = worst.max(e);
            assert!(e <= TOL, "sample {k}: {what} differs from Pinocchio by {e:e}");
        };
        let col = |v: &Value| {
            DMatrix::from_column_slice(samples[0]["q"].as_array().unwrap().len(), 1, vector(v).as_slice())
        };
        check("M", rbd::crba(&model, &mut ws, &q).unwrap().as_slice(), &matrix(&s["M"]));
        check("RNEA", rbd::rnea(&model, &mut ws, &q, &qd, &qdd).unwrap().as_slice(), &col(&s["tau_rnea"]));
        check("ABA", rbd::aba(&model, &mut ws, &q, &qd, &tau).unwrap().as_slice(), &col(&s["aba_qdd"]));
        check(
            "M⁻¹ (ABA)",
            rbd::mass_matrix_inverse(&model, &mut ws, &q).unwrap().as_slice(),
            &matrix(&s["Minv"]),
        );
        check(
            "M⁻¹ (Cholesky)",
            rbd::cholesky::mass_matrix_inverse(&model, &mut ws, &q).unwrap().as_slice(),
            &matrix(&s["Minv"]),
        );
        check("g", rbd::generalized_gravity(&model, &mut ws, &q).unwrap().as_slice(), &col(&s["g"]));
        check("C", rbd::coriolis_matrix(&model, &mut ws, &q, &qd).unwrap().as_slice(), &matrix(&s["C"]));
        // the fixture must be able to fail: without the armature M is off by diag(a)
        let mut wp = Workspace::new(&plain);
        let e = rel(rbd::crba(&plain, &mut wp, &q).unwrap().as_slice(), matrix(&s["M"]).as_slice());
        assert!(e > 1e-3, "sample {k}: the armature-free M matches the fixture ({e:e})");
    }
    println!("armature vs Pinocchio {}: worst {worst:.1e}", meta["pinocchio_version"]);
}
