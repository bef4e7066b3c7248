//! Fuzz the URDF loader: any input must give a typed error or a model whose algorithms return
//! finite results or typed errors — never a panic, an abort (stack overflow, OOM) or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::DVector;
use rbd::{FrameId, LoadOptions, Model, Workspace};

fn finite<'a>(what: &str, v: impl IntoIterator<Item = &'a f64>) {
    for x in v {
        assert!(x.is_finite(), "{what}: Ok with non-finite {x}");
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&flags, rest)) = data.split_first() else { return };
    let Ok(text) = std::str::from_utf8(rest) else { return };
    let opts = LoadOptions { strict: flags & 1 != 0, mimic_as_independent: flags & 2 != 0 };
    let Ok(model) = Model::from_urdf_str_with(text, opts) else { return };
    let Ok(mut ws) = Workspace::try_new(&model) else { return };
    let n = model.nv();
    let tool = FrameId(model.frames().len() - 1);
    for s in [0.0, 0.7, 3.0] {
        let q = DVector::from_fn(n, |i, _| s * (i as f64 + 1.0).sin());
        let qd = DVector::from_fn(n, |i, _| s * (i as f64 + 2.0).cos());
        if let Ok(v) = rbd::rnea(&model, &mut ws, &q, &qd, &qd) {
            finite("rnea", v.iter());
        }
        if let Ok(v) = rbd::aba(&model, &mut ws, &q, &qd, &qd) {
            finite("aba", v.iter());
        }
        if let Ok(v) = rbd::crba(&model, &mut ws, &q) {
            finite("crba", v.iter());
        }
        if let Ok(v) = rbd::coriolis_matrix(&model, &mut ws, &q, &qd) {
            finite("coriolis", v.iter());
        }
        if let Ok(v) = rbd::cholesky::forward_dynamics(&model, &mut ws, &q, &qd, &qd) {
            finite("forward dynamics", v.iter());
        }
        if let Ok(v) = rbd::mass_matrix_inverse(&model, &mut ws, &q) {
            finite("M⁻¹", v.iter());
        }
        if let Ok(t) = rbd::kinetic_energy(&model, &mut ws, &q, &qd) {
            finite("kinetic energy", [t].iter());
        }
        if let Ok(m) = rbd::frame_motion(&model, &mut ws, &q, &qd, tool) {
            finite("J̇q̇", m.jdot_qd.iter());
        }
        if rbd::compute_all_terms(&model, &mut ws, &q, &qd).is_ok() {
            finite("compute_all_terms", ws.mass_matrix().iter().chain(ws.nonlinear_effects().iter()));
        }
    }
});
