//! The shipped freeform part `models/freeform_panel.obj`: it is exactly what its generator
//! (`cargo run --example freeform_panel`) writes, it stays a modest file, and the mesh's
//! curvature estimate — what the contact constraint uses as ∇²φ — matches the analytic
//! curvature of the panel's height field; the same part as STL gives the same surface.

use std::path::Path;

use hfic::constraints::rbd::Se3;
use hfic::constraints::{Mesh, Surface, SurfacePoint};
use nalgebra::Vector3;

#[path = "../examples/freeform_panel/panel.rs"]
mod panel;

fn shipped() -> Mesh {
    Mesh::from_file(Path::new(env!("CARGO_MANIFEST_DIR")).join(panel::FILE), Se3::identity()).unwrap()
}

/// Points of the polishing path of `scenarios/freeform_panel.toml` (eight, a = 0.12 m,
/// b = 0.16 m about the origin), in the panel's (x, y).
fn path_points(n: usize) -> impl Iterator<Item = (f64, f64)> {
    (0..n).map(move |k| {
        let s = std::f64::consts::TAU * k as f64 / n as f64;
        (0.12 * s.sin(), 0.08 * (2.0 * s).sin())
    })
}

#[test]
fn the_shipped_part_is_what_the_generator_writes() {
    let file = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(panel::FILE)).unwrap();
    assert!(
        file == panel::obj_text(),
        "models/freeform_panel.obj is stale: cargo run --example freeform_panel"
    );
    assert!(file.len() < 1 << 20, "{} bytes", file.len());
    let m = shipped();
    assert_eq!(
        (m.vertices().len(), m.triangles().len()),
        ((panel::NX + 1) * (panel::NY + 1), 2 * panel::NX * panel::NY)
    );
    // the dome's top at the file's origin, normal +z: where tool_start puts the tool
    let top = m.point_at(&nalgebra::Vector2::zeros()).unwrap();
    assert!(top.norm() < 1e-15, "{top:?}");
    let mut sp = SurfacePoint::default();
    m.query(&top, &mut sp).unwrap();
    assert!((sp.normal - Vector3::z()).norm() < 1e-3, "{:?}", sp.normal);
}

#[test]
fn the_curvature_estimate_matches_the_panel() {
    let m = shipped();
    // principal radii along the path: 0.25 .. 0.5 m (the scenario's description)
    let (mut rmin, mut rmax) = (f64::INFINITY, 0.0_f64);
    for (x, y) in path_points(400) {
        let (k1, k2) = panel::principal_curvatures(x, y);
        assert!(k2 > 0.0, "convex everywhere on the path");
        rmin = rmin.min(1.0 / k1);
        rmax = rmax.max(1.0 / k2);
    }
    assert!(rmin > 0.24 && rmin < 0.26 && rmax > 0.45 && rmax < 0.55, "radii {rmin} .. {rmax} m");

    // vertex shape operators: relative error ‖S_v − S‖ r_min, interior (more than two rings
    // from the rim) and on the rings next to the rim
    let h = 2.0 * panel::HALF_X / panel::NX as f64;
    let (mut inner, mut rim) = (0.0_f64, 0.0_f64);
    for (v, s) in m.vertices().iter().zip(m.vertex_shape_operators()) {
        let e = (s - panel::shape_operator(v.x, v.y)).norm() * rmin;
        let edge = (panel::HALF_X - v.x.abs()).min(panel::HALF_Y - v.y.abs());
        if edge > 2.5 * h { inner = inner.max(e) } else { rim = rim.max(e) }
    }
    println!("vertex curvature ‖S_v − S‖ · r_min: interior {inner:.2e}, rim rings {rim:.2e}");
    assert!(inner < 2e-3 && rim < 3e-2, "interior {inner:e}, rim {rim:e}");

    // what the constraint sees on the path: n, ∇²φ and the principal curvatures of ∇²φ
    let mut sp = SurfacePoint::default();
    let (mut dn, mut dh, mut dk) = (0.0_f64, 0.0_f64, 0.0_f64);
    for (x, y) in path_points(400) {
        m.query(&Vector3::new(x, y, panel::height(x, y)), &mut sp).unwrap();
        dn = dn.max((sp.normal - panel::normal(x, y)).norm());
        dh = dh.max((sp.hessian - panel::shape_operator(x, y)).norm() * rmin);
        let e = sp.hessian.symmetric_eigen().eigenvalues;
        let mut k: Vec<f64> = e.iter().copied().collect();
        k.sort_by(|a, b| b.total_cmp(a));
        let (k1, k2) = panel::principal_curvatures(x, y);
        dk = dk.max(((k[0] - k1) / k1).abs()).max(((k[1] - k2) / k2).abs());
    }
    println!(
        "on the path: |n − n_exact| {dn:.2e}, ‖∇²φ − S‖ · r_min {dh:.2e}, principal curvatures {dk:.2e} relative"
    );
    assert!(dn < 1e-3 && dh < 3e-3 && dk < 3e-3, "n {dn:e}, ∇²φ {dh:e}, κ {dk:e}");

    // 1 cm above the part: ∇²φ = S (I + φS)⁻¹ of the analytic S at the foot point
    for (x, y) in path_points(50) {
        let n = panel::normal(x, y);
        let c = Vector3::new(x, y, panel::height(x, y));
        m.query(&(c + n * 0.01), &mut sp).unwrap();
        assert!((sp.phi - 0.01).abs() < 2e-5, "φ = {}", sp.phi);
        let s = panel::shape_operator(x, y);
        let want = s * (nalgebra::Matrix3::identity() + s * 0.01).try_inverse().unwrap();
        assert!((sp.hessian - want).norm() * rmin < 5e-3, "at ({x}, {y}) + 1 cm");
    }
}

#[test]
fn the_panel_as_stl_gives_the_same_surface() {
    let m = shipped();
    let dir = std::env::temp_dir().join(format!("hfic-panel-stl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // an STL soup of the panel (3 vertices per facet, single precision), written by hand
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(m.triangles().len() as u32).to_le_bytes());
    for t in m.triangles() {
        bytes.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in m.vertices()[i as usize].iter() {
                bytes.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(dir.join("panel.stl"), bytes).unwrap();
    let stl = Mesh::from_file(dir.join("panel.stl"), Se3::identity()).unwrap();
    assert_eq!(stl.vertices().len(), m.vertices().len(), "welded");
    let (mut a, mut b) = (SurfacePoint::default(), SurfacePoint::default());
    for (x, y) in path_points(100) {
        let p = Vector3::new(x, y, panel::height(x, y) + 0.003);
        m.query(&p, &mut a).unwrap();
        stl.query(&p, &mut b).unwrap();
        assert!((a.phi - b.phi).abs() < 1e-6 && (a.normal - b.normal).norm() < 1e-5);
        assert!((a.hessian - b.hessian).norm() < 1e-3 && (a.uv - b.uv).norm() < 1e-6);
    }
    std::fs::remove_dir_all(&dir).ok();
}
