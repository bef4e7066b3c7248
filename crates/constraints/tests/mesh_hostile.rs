//! Hostile mesh inputs (issue "Reliability II"): devices, folders and coordinates beyond the
//! documented bound are one-line typed errors naming the file, the vertex and the value.

use std::path::PathBuf;

use constraints::mesh::MAX_COORDINATE;
use constraints::mesh::file::{self, MeshFileOptions};
use constraints::{ConstraintError, Mesh};
use nalgebra::Vector3;
use rbd::Se3;

/// A fresh folder for this test's files.
fn folder(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("constraints-mesh-hostile-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn error_of(path: &std::path::Path) -> (ConstraintError, String) {
    let e = Mesh::from_file(path, Se3::identity()).unwrap_err();
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "{msg}");
    (e, msg)
}

#[cfg(unix)]
#[test]
fn devices_and_folders_are_refused_before_reading() {
    let dir = folder("devices");
    for (dev, name) in [("/dev/urandom", "urandom.stl"), ("/dev/zero", "zero.stl"), ("/dev/zero", "zero.obj")]
    {
        if !std::path::Path::new(dev).exists() {
            continue;
        }
        let link = dir.join(name);
        std::os::unix::fs::symlink(dev, &link).unwrap();
        let t = std::time::Instant::now();
        let (e, msg) = error_of(&link);
        assert!(
            matches!(
                &e,
                ConstraintError::MeshFileRefused(hfic_io::ReadError::NotAFile { what: "device", .. })
            ),
            "{e:?}"
        );
        assert_eq!(msg, format!("{} is a device, not a regular mesh file", link.display()));
        assert!(t.elapsed().as_secs() < 1);
    }
    let sub = dir.join("part.obj");
    std::fs::create_dir(&sub).unwrap();
    let (e, msg) = error_of(&sub);
    assert!(matches!(
        &e,
        ConstraintError::MeshFileRefused(hfic_io::ReadError::NotAFile { what: "folder", .. })
    ));
    assert_eq!(msg, format!("{} is a folder, not a regular mesh file", sub.display()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn coordinates_beyond_the_bound_are_named_as_such() {
    let dir = folder("coords");
    // 1e154: the area of a triangle overflows (was reported as "degenerate … = inf m²")
    let p = dir.join("huge.obj");
    std::fs::write(&p, "v 0 0 0\nv 1e154 0 0\nv 0 1e154 0\nf 1 2 3\n").unwrap();
    let (e, msg) = error_of(&p);
    assert!(matches!(e, ConstraintError::MeshFileFormat { .. }), "{e:?}");
    assert_eq!(
        msg,
        format!(
            "mesh file {}: vertex 1 has a coordinate of 1e154 m (after scale 1): beyond the bound |x| <= 1e6 m",
            p.display()
        )
    );
    // a binary STL with single-precision 3.4e38 coordinates
    let p = dir.join("huge.stl");
    let v = |x: f32, y: f32| stl_io::Vertex::new([x, y, 0.0]);
    let tri = stl_io::Triangle {
        normal: stl_io::Normal::new([0.0, 0.0, 1.0]),
        vertices: [v(0.0, 0.0), v(3.4e38, 0.0), v(0.0, 3.4e38)],
    };
    stl_io::write_stl(&mut std::fs::File::create(&p).unwrap(), [tri].iter()).unwrap();
    let (e, msg) = error_of(&p);
    assert!(matches!(e, ConstraintError::MeshFileFormat { .. }), "{e:?}");
    assert!(msg.contains("vertex 1 has a coordinate of 3.3999999521443642e38 m"), "{msg}");
    // the bound holds after scaling: 2e9 mm is 2e6 m (refused), 2e6 mm is 2 km (loads)
    let p = dir.join("mm.obj");
    std::fs::write(&p, "v 0 0 0\nv 2e9 0 0\nv 0 2e9 0\nf 1 2 3\n").unwrap();
    let opts = MeshFileOptions { scale: 1e-3, ..Default::default() };
    let e = Mesh::from_file_with(&p, Se3::identity(), &opts).unwrap_err();
    assert!(
        e.to_string().ends_with(
            "vertex 1 has a coordinate of 2000000 m (after scale 0.001): beyond the bound |x| <= 1e6 m"
        ),
        "{e}"
    );
    std::fs::write(&p, "v 0 0 0\nv 2e6 0 0\nv 0 2e6 0\nf 1 2 3\n").unwrap();
    Mesh::from_file_with(&p, Se3::identity(), &opts).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();

    // Mesh::new: the same bound, naming the vertex
    let verts =
        vec![Vector3::zeros(), Vector3::new(0.0, 2.0 * MAX_COORDINATE, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let e = Mesh::new(verts, vec![[0, 2, 1]], Se3::identity()).unwrap_err();
    assert!(matches!(e, ConstraintError::BadMesh { .. }), "{e:?}");
    assert_eq!(e.to_string(), "mesh: vertex 1 has a coordinate of 2000000 m: beyond the bound |x| <= 1e6 m");
}

/// The definition of [`file::weld`]: each point merges into the first kept point within the
/// tolerance, else is kept. O(n²), for small inputs.
fn weld_by_definition(points: &[Vector3<f64>], tol: f64) -> (Vec<Vector3<f64>>, Vec<u32>) {
    let (mut kept, mut remap) = (Vec::<Vector3<f64>>::new(), Vec::new());
    for p in points {
        let j = kept.iter().position(|k| (k - p).norm_squared() <= tol * tol).unwrap_or_else(|| {
            kept.push(*p);
            kept.len() - 1
        });
        remap.push(j as u32);
    }
    (kept, remap)
}

#[test]
fn weld_with_repeated_points_matches_its_definition() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for _ in 0..50 {
        let tol = 0.1;
        let mut points: Vec<Vector3<f64>> = Vec::new();
        for _ in 0..300 {
            // many exact repeats (STL facets share corners), near misses and chains 0.8 tol apart
            let p = match rng.random_range(0..4) {
                0 if !points.is_empty() => points[rng.random_range(0..points.len())],
                1 if !points.is_empty() => {
                    points[rng.random_range(0..points.len())]
                        + Vector3::new(0.08 * rng.random::<f64>(), 0.0, 0.0)
                }
                _ => Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0),
            };
            points.push(p);
        }
        assert_eq!(file::weld(&points, tol), weld_by_definition(&points, tol));
    }
}

#[test]
fn a_fan_of_50k_triangles_loads_in_linear_time() {
    // one centre vertex in every triangle (a CAD cap): its rim's full 2-rings made the normal
    // fits O(k²) (20,000 triangles: 21 s, 80,000: 471 s)
    let n = 50_000u32;
    let mut v = vec![Vector3::zeros()];
    v.extend((0..n).map(|k| {
        let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
        Vector3::new(a.cos(), a.sin(), 0.0)
    }));
    let t: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    let start = std::time::Instant::now();
    let m = Mesh::new(v, t, Se3::identity()).unwrap();
    assert_eq!(m.triangles().len(), n as usize);
    assert!(start.elapsed().as_secs() < 10, "{:?}", start.elapsed());
}
