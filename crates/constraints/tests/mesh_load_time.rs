//! Load time of a 250k-triangle mesh from OBJ and binary STL files (ignored by default: a
//! measurement, not a check). Run in release:
//! `cargo test --release -p constraints --test mesh_load_time -- --ignored --nocapture`.

use std::time::Instant;

use constraints::Mesh;
use constraints::mesh::file::{self, MeshFileOptions};
use rbd::Se3;

#[test]
#[ignore = "a measurement: run with --ignored --nocapture (release)"]
fn a_250k_triangle_mesh_loads_in_linearithmic_time() {
    let dir = std::env::temp_dir().join(format!("constraints-mesh-load-time-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = |x: f64, y: f64| -x * x / 0.6 - y * y / 0.4 + 0.1 * x * y;
    for n in [88, 177, 354] {
        let t = Instant::now();
        let m = Mesh::height_field(f, (-0.1, 0.1), (-0.08, 0.08), n, n, Se3::identity()).unwrap();
        let built = t.elapsed();
        let obj = dir.join("part.obj");
        let mut w = std::fs::File::create(&obj).unwrap();
        file::write_obj(&mut w, m.vertices(), m.triangles(), "load time").unwrap();
        drop(w);
        let stl = dir.join("part.stl");
        let v = |i: u32| {
            let p = m.vertices()[i as usize];
            stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32])
        };
        let tris: Vec<_> = m
            .triangles()
            .iter()
            .map(|t| stl_io::Triangle {
                normal: stl_io::Normal::new([0.0; 3]),
                vertices: [v(t[0]), v(t[1]), v(t[2])],
            })
            .collect();
        stl_io::write_stl(&mut std::fs::File::create(&stl).unwrap(), tris.iter()).unwrap();
        for p in [&obj, &stl] {
            let t = Instant::now();
            let (vs, ts) = file::read(p, &MeshFileOptions::default()).unwrap();
            let read = t.elapsed();
            let t = Instant::now();
            let mesh = Mesh::new(vs, ts, Se3::identity()).unwrap();
            let new = t.elapsed();
            eprintln!(
                "{} triangles, {}: read + weld {read:.2?}, Mesh::new {new:.2?} (height_field {built:.2?})",
                mesh.triangles().len(),
                p.extension().unwrap().to_string_lossy()
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
#[ignore = "a measurement: run with --ignored --nocapture (release)"]
fn a_fan_loads_in_linear_time() {
    use nalgebra::Vector3;
    // sizes: MESH_FAN (comma separated; default 20000,250000)
    let sizes = std::env::var("MESH_FAN").unwrap_or_else(|_| "20000,250000".into());
    for n in sizes.split(',').map(|s| s.trim().parse::<u32>().unwrap()) {
        let mut v = vec![Vector3::zeros()];
        v.extend((0..n).map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
            Vector3::new(a.cos(), a.sin(), 0.0)
        }));
        let t: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        let start = Instant::now();
        let m = Mesh::new(v, t, Se3::identity()).unwrap();
        eprintln!("fan of {} triangles: Mesh::new {:.2?}", m.triangles().len(), start.elapsed());
    }
}
