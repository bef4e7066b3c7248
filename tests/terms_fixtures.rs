//! The fused pass (`rbd::compute_all_terms` and its getters) against the single-algorithm
//! functions on every committed Pinocchio fixture's states: 1e-12 relative (to the largest
//! entry of each quantity), and the typed errors of reading a stage that is not computed.

use std::path::Path;

use hfic::conformance::read_oracle;
use hfic::rbd::{self, LoadOptions, Model, RbdError, Workspace};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `max |a − b| / max(1, max |b|)` over the entries.
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn cases() -> Vec<(String, Model, String, Vec<(DVector<f64>, DVector<f64>)>)> {
    let text = std::fs::read_to_string(root().join("tests/fixtures/manifest.json")).unwrap();
    let manifest: Value = serde_json::from_str(&text).unwrap();
    let mut out = Vec::new();
    for case in manifest.as_array().unwrap() {
        let s = |k: &str| case[k].as_str().unwrap().to_string();
        let opts = LoadOptions { mimic_as_independent: true, ..Default::default() };
        let mut model = Model::from_urdf_file_with(root().join(s("urdf")), opts).unwrap();
        let lock: Vec<&str> =
            case["lock"].as_array().map(|a| a.iter().filter_map(Value::as_str).collect()).unwrap_or_default();
        if !lock.is_empty() {
            model = model.reduced(&lock, &vec![0.0; lock.len()]).unwrap();
        }
        let input = read_oracle(&std::fs::read_to_string(root().join(s("fixture"))).unwrap()).unwrap();
        // the fixture's joint order may differ from the model's: map by name
        let names: Vec<String> = model.joint_names().map(str::to_string).collect();
        let order: Vec<usize> = match &input.joint_names {
            Some(file) => names.iter().map(|n| file.iter().position(|f| f == n).unwrap()).collect(),
            None => (0..names.len()).collect(),
        };
        let states = input
            .samples
            .iter()
            .map(|smp| {
                let q = DVector::from_fn(names.len(), |i, _| smp.q[order[i]]);
                let qd = DVector::from_fn(names.len(), |i, _| smp.qd[order[i]]);
                (q, qd)
            })
            .collect();
        out.push((s("name"), model, s("tip"), states));
    }
    assert!(out.len() >= 10, "manifest lists {} fixtures", out.len());
    out
}

#[test]
fn getters_equal_the_single_algorithms_on_every_fixture() {
    let mut checked = 0;
    for (name, model, tip, states) in cases() {
        let tip = model.frame_id(&tip).unwrap();
        let mut fused = Workspace::new(&model);
        let mut single = Workspace::new(&model);
        for (q, qd) in &states {
            rbd::compute_all_terms(&model, &mut fused, q, qd).unwrap();
            let m = rbd::crba(&model, &mut single, q).unwrap().clone();
            assert!(rel(fused.mass_matrix().as_slice(), m.as_slice()) < 1e-12, "{name}: M");
            let nle = rbd::nonlinear_effects(&model, &mut single, q, qd).unwrap().clone();
            assert!(rel(fused.nonlinear_effects().as_slice(), nle.as_slice()) < 1e-12, "{name}: C q̇ + g");
            let g = rbd::generalized_gravity(&model, &mut single, q).unwrap().clone();
            assert!(rel(fused.gravity_torques().as_slice(), g.as_slice()) < 1e-12, "{name}: g");
            let c = rbd::coriolis_matrix(&model, &mut single, q, qd).unwrap().clone();
            let c_fused = rbd::compute_coriolis(&model, &mut fused).unwrap();
            assert!(rel(c_fused.as_slice(), c.as_slice()) < 1e-12, "{name}: C");
            // every frame's placement and Jacobian, the tip's full motion
            for k in 0..model.frames().len() {
                let id = rbd::FrameId(k);
                let x = rbd::frame_placement(&model, &mut single, q, id).unwrap();
                let y = rbd::get_frame_placement(&model, &fused, id).unwrap();
                assert!(rel(y.rotation.as_slice(), x.rotation.as_slice()) < 1e-12, "{name}: R of frame {k}");
                assert!(rel(y.translation.as_slice(), x.translation.as_slice()) < 1e-12, "{name}: p {k}");
                let j = rbd::frame_jacobian(&model, &mut single, q, id).unwrap().clone();
                let jf = rbd::get_frame_jacobian(&model, &mut fused, id).unwrap();
                assert!(rel(jf.as_slice(), j.as_slice()) < 1e-12, "{name}: J of frame {k}");
            }
            let fm = rbd::frame_motion(&model, &mut single, q, qd, tip).unwrap();
            let jdot = single.jacobian_dot().clone();
            let gm = rbd::get_frame_motion(&model, &mut fused, tip).unwrap();
            assert!(rel(gm.jdot_qd.as_slice(), fm.jdot_qd.as_slice()) < 1e-12, "{name}: J̇q̇");
            assert!(rel(&gm.velocity.to_vector().as_slice(), fm.velocity.to_vector().as_slice()) < 1e-12);
            assert!(rel(fused.jacobian_dot().as_slice(), jdot.as_slice()) < 1e-12, "{name}: J̇");
            // the factor of the fused M, and M⁻¹ from it
            let minv = rbd::cholesky::mass_matrix_inverse(&model, &mut single, q).unwrap().clone();
            rbd::cholesky::factor(&model, &mut fused).unwrap();
            let minv_f = rbd::get_mass_matrix_inverse(&model, &mut fused).unwrap();
            assert!(rel(minv_f.as_slice(), minv.as_slice()) < 1e-10, "{name}: M⁻¹");
            // the articulated-body recursion (Carpentier & Mansard 2018) gives the same M⁻¹
            let minv_aba = rbd::mass_matrix_inverse(&model, &mut single, q).unwrap();
            assert!(rel(minv_aba.as_slice(), minv.as_slice()) < 1e-10, "{name}: M⁻¹ by ABA recursion");
            checked += 1;
        }
    }
    assert!(checked >= 120, "{checked} states");
}

#[test]
fn reading_a_stage_that_is_not_computed_is_a_typed_error() {
    let model = Model::from_urdf_file(root().join("models/lwr4plus.urdf")).unwrap();
    let mut ws = Workspace::new(&model);
    let n = model.nv();
    let (q, qd) = (DVector::from_element(n, 0.3), DVector::from_element(n, 0.5));
    let tip = model.frame_id("lwr_tool_tip").unwrap();
    let not_computed = |e: RbdError| matches!(e, RbdError::NotComputed { .. });
    // a fresh workspace holds nothing
    assert!(not_computed(rbd::get_frame_jacobian(&model, &mut ws, tip).unwrap_err()));
    assert!(not_computed(rbd::compute_coriolis(&model, &mut ws).unwrap_err()));
    let mut b = DVector::from_element(n, 1.0);
    assert!(not_computed(rbd::cholesky::solve(&model, &ws, &mut b).unwrap_err()));
    // computed, then overwritten by another algorithm at another state
    rbd::compute_all_terms(&model, &mut ws, &q, &qd).unwrap();
    assert!(rbd::get_frame_motion(&model, &mut ws, tip).is_ok());
    rbd::rnea(&model, &mut ws, &qd, &q, &q).unwrap();
    assert!(not_computed(rbd::get_frame_placement(&model, &ws, tip).unwrap_err()));
    // a failed factorisation leaves no factor to solve with
    rbd::compute_all_terms(&model, &mut ws, &q, &qd).unwrap();
    let shift = DVector::from_element(n, -1e6);
    assert!(rbd::cholesky::factor_shifted(&model, &mut ws, &shift).is_err());
    assert!(not_computed(rbd::cholesky::solve(&model, &ws, &mut b).unwrap_err()));
    // the shifted factor solves (M + diag d) x = b
    let d = DVector::from_fn(n, |i, _| 0.1 * (i + 1) as f64);
    rbd::cholesky::factor_shifted(&model, &mut ws, &d).unwrap();
    let mut x = b.clone();
    rbd::cholesky::solve(&model, &ws, &mut x).unwrap();
    let a = ws.mass_matrix() + DMatrix::from_diagonal(&d);
    assert!(rel((a * &x).as_slice(), b.as_slice()) < 1e-12);
}
