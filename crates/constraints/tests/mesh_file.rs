//! Meshes from OBJ and STL files: the same part written as OBJ, binary STL and ASCII STL reads
//! back to the same surface; welding joins the STL's per-facet vertices; every bad file is a
//! typed error that names the file and the problem, never a panic.

use std::path::{Path, PathBuf};

use constraints::mesh::file::{self, MeshFileOptions, MeshFormat};
use constraints::{ConstraintError, Mesh, Surface, SurfacePoint};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::Se3;

/// A doubly curved bump z = −x²/0.6 − y²/0.4 + 0.1 x y over 0.2 × 0.16 m, 20 × 16 quads.
fn bump() -> Mesh {
    let f = |x: f64, y: f64| -x * x / 0.6 - y * y / 0.4 + 0.1 * x * y;
    Mesh::height_field(f, (-0.1, 0.1), (-0.08, 0.08), 20, 16, Se3::identity()).unwrap()
}

fn pose() -> Se3 {
    Se3::from_xyz_rpy([0.5, -0.1, 0.2], [0.1, -0.2, 0.3])
}

/// A fresh folder for this test's files.
fn folder(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("constraints-mesh-file-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stl_triangles(m: &Mesh) -> Vec<stl_io::Triangle> {
    let v = |i: u32| {
        let p = m.vertices()[i as usize];
        stl_io::Vertex::new([p.x as f32, p.y as f32, p.z as f32])
    };
    m.triangles()
        .iter()
        .map(|t| stl_io::Triangle {
            normal: stl_io::Normal::new([0.0; 3]),
            vertices: [v(t[0]), v(t[1]), v(t[2])],
        })
        .collect()
}

/// `b`'s triangles in `a`'s vertex numbering (vertices matched by position within 1e-6 m);
/// `None` if a vertex has no match.
fn renumbered(a: &Mesh, b: &Mesh) -> Option<Vec<[u32; 3]>> {
    let map: Option<Vec<u32>> = b
        .vertices()
        .iter()
        .map(|v| a.vertices().iter().position(|w| (v - w).norm() < 1e-6).map(|i| i as u32))
        .collect();
    let map = map?;
    Some(b.triangles().iter().map(|t| t.map(|i| map[i as usize])).collect())
}

fn write_binary_stl(path: &Path, m: &Mesh) {
    let mut f = std::fs::File::create(path).unwrap();
    stl_io::write_stl(&mut f, stl_triangles(m).iter()).unwrap();
}

fn ascii_stl(m: &Mesh, header: &str) -> String {
    let mut s = format!("{header}\n");
    for t in stl_triangles(m) {
        s.push_str("  facet normal 0 0 0\n    outer loop\n");
        for v in t.vertices {
            s.push_str(&format!("      vertex {:e} {:e} {:e}\n", v.0[0], v.0[1], v.0[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid bump\n");
    s
}

fn write_obj(path: &Path, vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) {
    let mut out = Vec::new();
    file::write_obj(&mut out, vertices, triangles, "test part\nunits: m").unwrap();
    std::fs::write(path, out).unwrap();
}

#[test]
fn obj_and_stl_of_the_same_part_give_the_same_surface() {
    let dir = folder("roundtrip");
    let m = bump();
    write_obj(&dir.join("bump.obj"), m.vertices(), m.triangles());
    write_binary_stl(&dir.join("bump.stl"), &m);
    std::fs::write(dir.join("bump_ascii.STL"), ascii_stl(&m, "solid bump")).unwrap();

    // OBJ: exactly the vertices (shortest round-trip text) and triangles written, numbered in
    // the order the faces first use them
    let obj = Mesh::from_file(dir.join("bump.obj"), pose()).unwrap();
    assert_eq!(obj.vertices().len(), m.vertices().len());
    for v in obj.vertices() {
        assert!(m.vertices().contains(v), "{v:?} is not a written vertex");
    }
    assert!(renumbered(&m, &obj).as_deref() == Some(m.triangles()), "the written triangles");

    // STL: 3 vertices per facet in the file, welded back to the grid's vertices
    let stl = Mesh::from_file(dir.join("bump.stl"), pose()).unwrap();
    let ascii = Mesh::from_file(dir.join("bump_ascii.STL"), pose()).unwrap();
    for s in [&stl, &ascii] {
        assert_eq!(s.vertices().len(), m.vertices().len(), "welded to the shared vertices");
        assert!(renumbered(&m, s).as_deref() == Some(m.triangles()), "the grid's triangles");
        let rim = |x: &Mesh| x.boundary_vertices().iter().filter(|b| **b).count();
        assert_eq!(rim(s), rim(&m), "no seams left inside");
    }

    // queries near the surface agree to the single precision of STL coordinates
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let (mut a, mut b, mut c) = (SurfacePoint::default(), SurfacePoint::default(), SurfacePoint::default());
    let mut worst = [0.0_f64; 3];
    for _ in 0..300 {
        let (x, y, h) =
            (rng.random_range(-0.08..0.08), rng.random_range(-0.06..0.06), rng.random_range(-0.01..0.02));
        let local = Vector3::new(x, y, -x * x / 0.6 - y * y / 0.4 + 0.1 * x * y + h);
        let p = pose().transform_point(&local);
        obj.query(&p, &mut a).unwrap();
        stl.query(&p, &mut b).unwrap();
        ascii.query(&p, &mut c).unwrap();
        for q in [&b, &c] {
            worst[0] = worst[0].max((a.phi - q.phi).abs());
            worst[1] = worst[1].max((a.normal - q.normal).norm());
            worst[2] = worst[2].max((a.hessian - q.hessian).norm());
            assert!((a.uv - q.uv).norm() < 1e-6);
        }
    }
    assert!(worst[0] < 1e-6 && worst[1] < 1e-5 && worst[2] < 1e-3, "OBJ vs STL: {worst:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn welding_joins_near_duplicates_and_keeps_distinct_vertices() {
    let p = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1e-7, 0.0, 0.0),   // within 1e-6 of 0
        Vector3::new(0.0, -0.0, 0.0),   // equal to 0 (−0.0)
        Vector3::new(2e-6, 0.0, 0.0),   // beyond 1e-6 of 0: kept
        Vector3::new(0.01, 0.02, 0.03), // distinct
        Vector3::new(2.5e-6, 0.0, 0.0), // within 1e-6 of the kept 2e-6
    ];
    let (kept, remap) = file::weld(&p, 1e-6);
    assert_eq!(kept.len(), 3);
    assert_eq!(remap, vec![0, 0, 0, 1, 2, 1]);
    // tolerance 0: only exactly equal positions (0.0 and −0.0 are equal)
    let (kept, remap) = file::weld(&p, 0.0);
    assert_eq!(kept.len(), 5);
    assert_eq!(remap, vec![0, 1, 0, 2, 3, 4]);

    // a jittered STL soup: welded with the default tolerance, not with 0
    let dir = folder("weld");
    let m = bump();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut soup_v = Vec::new();
    let mut soup_t = Vec::new();
    for t in m.triangles() {
        let base = soup_v.len() as u32;
        for &i in t {
            let jitter = Vector3::new(rng.random_range(-2e-7..2e-7), rng.random_range(-2e-7..2e-7), 0.0);
            soup_v.push(m.vertices()[i as usize] + jitter);
        }
        soup_t.push([base, base + 1, base + 2]);
    }
    write_obj(&dir.join("soup.obj"), &soup_v, &soup_t);
    let welded = Mesh::from_file(dir.join("soup.obj"), Se3::identity()).unwrap();
    assert_eq!(welded.vertices().len(), m.vertices().len());
    let boundary = welded.boundary_vertices().iter().filter(|b| **b).count();
    assert_eq!(boundary, 2 * (20 + 16), "only the rim is open");
    // without welding every triangle is its own patch: all its vertices are on a boundary
    let opts = MeshFileOptions { weld_tolerance: 0.0, ..Default::default() };
    let (v, _) = file::read(&dir.join("soup.obj"), &opts).unwrap();
    assert_eq!(v.len(), soup_v.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_part_in_millimetres_is_scaled_to_metres() {
    let dir = folder("scale");
    let m = bump();
    let mm: Vec<Vector3<f64>> = m.vertices().iter().map(|v| v * 1000.0).collect();
    write_obj(&dir.join("mm.obj"), &mm, m.triangles());
    let opts = MeshFileOptions { scale: 1e-3, ..Default::default() };
    let s = Mesh::from_file_with(dir.join("mm.obj"), Se3::identity(), &opts).unwrap();
    let (mut a, mut b) = (SurfacePoint::default(), SurfacePoint::default());
    let p = Vector3::new(0.02, -0.01, 0.01);
    s.query(&p, &mut a).unwrap();
    m.query(&p, &mut b).unwrap();
    assert!((a.phi - b.phi).abs() < 1e-12 && (a.hessian - b.hessian).norm() < 1e-9);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stl_variants_read_binary_with_a_solid_header_and_ascii_without_a_name() {
    let dir = folder("stl");
    let m = bump();
    // binary with an 80-byte header that starts with "solid" (some CAD exporters write that)
    let mut bytes = Vec::new();
    stl_io::write_stl(&mut bytes, stl_triangles(&m).iter()).unwrap();
    bytes[..11].copy_from_slice(b"solid part ");
    std::fs::write(dir.join("solid_header.stl"), &bytes).unwrap();
    let a = Mesh::from_file(dir.join("solid_header.stl"), Se3::identity()).unwrap();
    assert!(renumbered(&m, &a).as_deref() == Some(m.triangles()));
    // ASCII whose first line is just "solid"
    std::fs::write(dir.join("noname.stl"), ascii_stl(&m, "solid")).unwrap();
    let b = Mesh::from_file(dir.join("noname.stl"), Se3::identity()).unwrap();
    assert!(renumbered(&m, &b).as_deref() == Some(m.triangles()));
    // parse() on bytes, as read() does on the file
    let (v, t) =
        file::parse(&bytes, MeshFormat::Stl, &MeshFileOptions::default(), Path::new("mem.stl")).unwrap();
    assert_eq!((v.len(), t.len()), (m.vertices().len(), m.triangles().len()));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The message of a failed `Mesh::from_file`, checked to name the file.
fn error_of(path: &Path) -> (ConstraintError, String) {
    let e = Mesh::from_file(path, Se3::identity()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(&path.display().to_string()), "names the file: {msg}");
    (e, msg)
}

#[test]
fn bad_files_are_typed_errors_that_name_the_file_and_the_problem() {
    let dir = folder("errors");
    let w = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let square = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

    // missing file
    let (e, msg) = error_of(&dir.join("missing.obj"));
    assert!(matches!(e, ConstraintError::MeshFileRead { .. }), "{msg}");
    // unknown or no extension
    let (e, msg) = error_of(&w("part.ply", "ply\n"));
    assert!(
        matches!(e, ConstraintError::MeshFileFormat { .. }) && msg.contains("`.ply`") && msg.contains(".obj"),
        "{msg}"
    );
    let (_, msg) = error_of(&w("part", square));
    assert!(msg.contains("extension none"), "{msg}");
    // empty: vertices but no faces; an empty STL
    let (e, msg) = error_of(&w("empty.obj", square));
    assert!(matches!(e, ConstraintError::MeshFileFormat { .. }) && msg.contains("no triangles"), "{msg}");
    let (_, msg) = error_of(&w("empty.stl", "solid x\nendsolid x\n"));
    assert!(msg.contains("no triangles"), "{msg}");
    // syntax
    let (e, msg) = error_of(&w("syntax.obj", "v 0 0 zero\nf 1 2 3\n"));
    assert!(matches!(e, ConstraintError::MeshFileFormat { .. }) && msg.contains("not a valid OBJ"), "{msg}");
    let (_, msg) = error_of(&w("index.obj", &format!("{square}f 1 2 9\n")));
    assert!(msg.contains("not a valid OBJ"), "{msg}");
    let (_, msg) = error_of(&w("truncated.stl", &String::from_utf8_lossy(&[7u8; 90])));
    assert!(msg.contains("not a valid STL"), "{msg}");
    let (_, msg) = error_of(&w("nan.obj", "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    assert!(msg.contains("not finite") || msg.contains("not a valid OBJ"), "{msg}");

    let geometry = |path: &Path, needle: &str| {
        let (e, msg) = error_of(path);
        match e {
            ConstraintError::MeshFileGeometry { source, .. } => {
                assert!(matches!(*source, ConstraintError::BadMesh { .. }), "{msg}");
            }
            other => panic!("expected MeshFileGeometry, got {other:?}"),
        }
        assert!(msg.contains(needle), "`{needle}` in: {msg}");
    };
    // degenerate (collinear corners)
    geometry(&w("degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n"), "degenerate");
    // collapsed by welding: two corners 1e-7 m apart
    geometry(&w("collapsed.obj", "v 0 0 0\nv 1e-7 0 0\nv 0 1 0\nf 1 2 3\n"), "collapses");
    // repeated facet
    geometry(&w("repeated.obj", &format!("{square}f 1 2 3\nf 1 2 3\n")), "repeats triangle 0");
    // non-manifold: three triangles on the edge (1, 2)
    geometry(
        &w("fin.obj", &format!("{square}v 1 0 1\nv 1 0 -1\nf 1 2 3\nf 2 1 5\nf 1 2 6\n")),
        "non-manifold",
    );
    // inconsistent orientation: the second triangle of the square flipped
    geometry(&w("flipped.obj", &format!("{square}f 1 2 3\nf 1 4 3\n")), "inconsistent orientation");
    // a polygon is split into a fan: the square as one quad face is fine
    let quad = Mesh::from_file(w("quad.obj", &format!("{square}f 1 2 3 4\n")), Se3::identity()).unwrap();
    assert_eq!(quad.triangles(), &[[0, 1, 2], [0, 2, 3]]);

    // bad options
    let p = w("ok.obj", &format!("{square}f 1 2 3 4\n"));
    for opts in [
        MeshFileOptions { scale: 0.0, ..Default::default() },
        MeshFileOptions { scale: f64::NAN, ..Default::default() },
        MeshFileOptions { weld_tolerance: -1.0, ..Default::default() },
    ] {
        let e = Mesh::from_file_with(&p, Se3::identity(), &opts).unwrap_err();
        assert!(matches!(e, ConstraintError::MeshFileFormat { .. }), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn with_pose_places_the_same_mesh_elsewhere() {
    let m = bump();
    let moved = m.clone().with_pose(pose()).unwrap();
    let (mut a, mut b) = (SurfacePoint::default(), SurfacePoint::default());
    let local = Vector3::new(0.03, 0.02, 0.01);
    m.query(&local, &mut a).unwrap();
    moved.query(&pose().transform_point(&local), &mut b).unwrap();
    assert!((a.phi - b.phi).abs() < 1e-12);
    assert!((pose().rotation * a.normal - b.normal).norm() < 1e-12);
    assert!((a.uv - b.uv).norm() < 1e-12);
    let bad = Se3::new(nalgebra::Matrix3::identity() * 2.0, Vector3::zeros());
    assert!(matches!(m.with_pose(bad), Err(ConstraintError::InvalidGeometry { .. })));
}
