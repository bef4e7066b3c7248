//! Generate the freeform part `models/freeform_panel.obj` (the doubly curved panel of
//! `scenarios/freeform_panel.toml`, defined in `panel.rs`), and print how well the mesh's
//! curvature estimate matches the analytic curvature of the panel.
//!
//! ```text
//! cargo run --release --example freeform_panel
//! ```
//!
//! `tests/freeform_panel.rs` checks that the shipped file is exactly what this writes.

use std::path::Path;

use hfic::constraints::rbd::Se3;
use hfic::constraints::{Mesh, Surface, SurfacePoint};
use nalgebra::Vector3;

mod panel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mesh = panel::mesh();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(panel::FILE);
    let out = panel::obj_text();
    std::fs::write(&path, &out)?;
    println!(
        "wrote {} ({} vertices, {} triangles, {} bytes)",
        path.display(),
        mesh.vertices().len(),
        mesh.triangles().len(),
        out.len()
    );

    // the principal radii over the part
    let (mut rmin, mut rmax) = (f64::INFINITY, 0.0_f64);
    for v in mesh.vertices() {
        let (k1, k2) = panel::principal_curvatures(v.x, v.y);
        rmin = rmin.min(1.0 / k1);
        rmax = rmax.max(1.0 / k2);
    }
    println!("principal radii of curvature over the part: {rmin:.3} .. {rmax:.3} m");
    let (mut pmin, mut pmax) = (f64::INFINITY, 0.0_f64);
    for k in 0..200 {
        let s = std::f64::consts::TAU * k as f64 / 200.0;
        let (k1, k2) = panel::principal_curvatures(0.12 * s.sin(), 0.08 * (2.0 * s).sin());
        pmin = pmin.min(1.0 / k1);
        pmax = pmax.max(1.0 / k2);
    }
    println!(
        "principal radii along the polishing path (eight, a = 0.12 m, b = 0.16 m): {pmin:.3} .. {pmax:.3} m"
    );

    // curvature estimate at the vertices vs analytic, interior and next to the boundary
    let loaded = Mesh::from_file(&path, Se3::identity())?;
    let (mut inner, mut ring) = (0.0_f64, 0.0_f64);
    let h = 2.0 * panel::HALF_X / panel::NX as f64;
    for (v, s) in loaded.vertices().iter().zip(loaded.vertex_shape_operators()) {
        let e = (s - panel::shape_operator(v.x, v.y)).norm() * rmin;
        let edge = (panel::HALF_X - v.x.abs()).min(panel::HALF_Y - v.y.abs());
        if edge > 2.5 * h { inner = inner.max(e) } else { ring = ring.max(e) }
    }
    println!(
        "vertex curvature |S_v - S| * r_min: interior (> 2 rings in) {inner:.2e}, boundary rings {ring:.2e}"
    );

    // queries on the surface at the eight's points
    let mut sp = SurfacePoint::default();
    let mut worst = (0.0_f64, 0.0_f64);
    for k in 0..200 {
        let s = std::f64::consts::TAU * k as f64 / 200.0;
        let (x, y) = (0.12 * s.sin(), 0.08 * (2.0 * s).sin());
        loaded.query(&Vector3::new(x, y, panel::height(x, y)), &mut sp)?;
        let dn = (sp.normal - panel::normal(x, y)).norm();
        let dh = (sp.hessian - panel::shape_operator(x, y)).norm() * rmin;
        worst = (worst.0.max(dn), worst.1.max(dh));
    }
    println!(
        "queries on the polishing path: |n - n_exact| {:.2e}, |∇²φ - S| * r_min {:.2e}",
        worst.0, worst.1
    );
    Ok(())
}
