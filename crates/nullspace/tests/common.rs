//! Shared helpers: task Jacobians of a tool point on a plane, from rbd.
#![allow(dead_code, unreachable_pub, missing_docs)]

use nalgebra::{DMatrix, DVector, Vector3};
use rbd::{FrameId, Model, Workspace};

pub fn repo(p: &str) -> String {
    format!("{}/../../{p}", env!("CARGO_MANIFEST_DIR"))
}

pub fn lwr() -> (Model, FrameId) {
    let m = Model::from_urdf_file(repo("models/lwr4plus.urdf")).unwrap();
    let f = m.frame_id("lwr_tool_tip").unwrap();
    (m, f)
}

pub fn panda() -> (Model, FrameId) {
    let opts = rbd::LoadOptions { mimic_as_independent: true, ..Default::default() };
    let m = Model::from_urdf_file_with(repo("tests/data/panda.urdf"), opts).unwrap();
    let f = m.frame_id("panda_hand_tcp").unwrap();
    (m, f)
}

/// Everything the extended Jacobian needs at (q, q̇), for a tool point on a plane with
/// normal n and tangents t1, t2 (no curvature, so the derivative rows are exact).
#[derive(Debug)]
pub struct Tasks {
    pub m: DMatrix<f64>,
    pub minv: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub j_phi: DMatrix<f64>,
    pub j_phi_dot: DMatrix<f64>,
    pub j_x: DMatrix<f64>,
    pub j_x_dot: DMatrix<f64>,
    pub j6: DMatrix<f64>,
}

pub fn tasks(model: &Model, tool: FrameId, q: &DVector<f64>, qd: &DVector<f64>) -> Tasks {
    let n = model.nv();
    let mut ws = Workspace::new(model);
    let m = rbd::crba(model, &mut ws, q).unwrap().clone();
    let minv = rbd::cholesky::mass_matrix_inverse(model, &mut ws, q).unwrap().clone();
    let c = rbd::coriolis_matrix(model, &mut ws, q, qd).unwrap().clone();
    rbd::frame_jacobian_dot(model, &mut ws, q, qd, tool).unwrap();
    let (j, jd) = (ws.jacobian().clone(), ws.jacobian_dot().clone());
    let nrm = Vector3::new(0.1, -0.2, 1.0).normalize();
    let t1 = Vector3::x().cross(&nrm).normalize();
    let t2 = nrm.cross(&t1);
    let row = |v: &Vector3<f64>, j: &nalgebra::Matrix6xX<f64>| {
        DMatrix::from_fn(1, n, |_, k| v.dot(&j.fixed_view::<3, 1>(0, k)))
    };
    let mut j_x = DMatrix::zeros(5, n);
    let mut j_x_dot = DMatrix::zeros(5, n);
    j_x.rows_mut(0, 1).copy_from(&row(&t1, &j));
    j_x.rows_mut(1, 1).copy_from(&row(&t2, &j));
    j_x_dot.rows_mut(0, 1).copy_from(&row(&t1, &jd));
    j_x_dot.rows_mut(1, 1).copy_from(&row(&t2, &jd));
    for r in 0..3 {
        for k in 0..n {
            j_x[(2 + r, k)] = j[(3 + r, k)];
            j_x_dot[(2 + r, k)] = jd[(3 + r, k)];
        }
    }
    let j6 = DMatrix::from_fn(6, n, |r, k| j[(r, k)]);
    Tasks { m, minv, c, j_phi: row(&nrm, &j), j_phi_dot: row(&nrm, &jd), j_x, j_x_dot, j6 }
}

pub fn rel(a: &[f64], b: &[f64]) -> f64 {
    let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    e / (1.0 + b.iter().map(|y| y.abs()).fold(0.0, f64::max))
}
