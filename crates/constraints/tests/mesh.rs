//! The triangle-mesh surface against the analytic cylinder and plane: curvature convergence of
//! the Rusinkiewicz estimator, φ / n / ∇²φ / chart derivatives / frame rate at random points,
//! the flat case, and every construction and query error.
//!
//! Run with `--nocapture` to see the convergence table quoted in the docs of `src/mesh.rs`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use constraints::mesh::VertexNormals;
use constraints::{ConstraintError, Cylinder, Mesh, Surface, SurfacePoint};
use nalgebra::{Matrix3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::Se3;

/// Cylinder radius \[m\].
const R: f64 = 0.1;
/// Half height of the patch \[m\].
const HH: f64 = 0.08;
/// Angle range: β ∈ −π/2 ± π/4, so the patch faces local +Z (a height field over local x, y).
const BETA: (f64, f64) = (-FRAC_PI_2 - FRAC_PI_4, -FRAC_PI_2 + FRAC_PI_4);
/// Resolutions: segments around (and along) over the same patch.
const RES: [usize; 3] = [8, 16, 32];

fn pose() -> Se3 {
    Se3::from_xyz_rpy([0.4, -0.2, 0.3], [0.3, -0.2, 0.5])
}

fn patch(n: usize) -> Mesh {
    Mesh::cylinder_patch(R, HH, BETA, n, n, pose()).unwrap()
}

fn bad_mesh_message(r: constraints::Result<Mesh>) -> String {
    match r {
        Err(ConstraintError::BadMesh { what }) => what,
        other => panic!("expected BadMesh, got {other:?}"),
    }
}

// ---- (a) curvature convergence -------------------------------------------------------------

/// Max over interior vertices of (|κ_across − 1/r|, |κ_along|, ‖S_v − e_β e_βᵀ/r‖), times r.
fn curvature_errors(mesh: &Mesh) -> [f64; 3] {
    let mut err = [0.0f64; 3];
    let a = Vector3::y();
    for (i, x) in mesh.vertices().iter().enumerate() {
        if mesh.boundary_vertices()[i] {
            continue;
        }
        let s = mesh.vertex_shape_operators()[i];
        let e_rho = Vector3::new(x.x, 0.0, x.z).normalize();
        let e_beta = a.cross(&e_rho);
        let across = e_beta.dot(&(s * e_beta));
        let along = a.dot(&(s * a));
        let full = (s - e_beta * e_beta.transpose() / R).norm();
        err[0] = err[0].max((across - 1.0 / R).abs() * R);
        err[1] = err[1].max(along.abs() * R);
        err[2] = err[2].max(full * R);
    }
    err
}

#[test]
fn curvature_converges_on_cylinder_patch() {
    let errs: Vec<[f64; 3]> = RES.iter().map(|&n| curvature_errors(&patch(n))).collect();
    println!("curvature, interior vertices (errors × r):");
    println!("| N | κ_across | κ_along | ‖ΔS‖ |");
    for (n, e) in RES.iter().zip(&errs) {
        println!("| {n} | {:.2e} | {:.2e} | {:.2e} |", e[0], e[1], e[2]);
    }
    for k in 0..3 {
        for w in errs.windows(2) {
            assert!(w[1][k] < w[0][k], "error {k} does not shrink: {errs:?}");
        }
    }
    assert!(errs[2][2] < 0.05, "{errs:?}");

    // normals: radial, outward, at every vertex (boundary ones through the quadric fit)
    let mesh = patch(16);
    for (x, n) in mesh.vertices().iter().zip(mesh.vertex_normals()) {
        let e_rho = Vector3::new(x.x, 0.0, x.z).normalize();
        assert!(n.dot(&e_rho) > 0.999, "normal {n} at {x}");
    }
}

// ---- (b) φ, n, ∇²φ, chart and frame against the analytic cylinder ----------------------------

/// Local (x, y) of the analytic closest point: the chart the mesh uses.
fn chart_exact(cyl: &Cylinder, p: &Vector3<f64>) -> Vector2<f64> {
    let mut sp = SurfacePoint::default();
    cyl.query(p, &mut sp).unwrap();
    let pose = cyl.pose();
    let cl = pose.rotation.transpose() * (sp.closest - pose.translation);
    Vector2::new(cl.x, cl.y)
}

/// Random world points with ρ ∈ r (1 ± 0.3) over the middle 60 % of the patch.
fn sample_points(count: usize) -> Vec<Vector3<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mid = 0.5 * (BETA.0 + BETA.1);
    let half = 0.5 * (BETA.1 - BETA.0);
    (0..count)
        .map(|_| {
            let beta = mid + 0.6 * half * rng.random_range(-1.0..1.0);
            let y = 0.6 * HH * rng.random_range(-1.0..1.0);
            let rho = R * (1.0 + rng.random_range(-0.3..0.3));
            let pl = Vector3::new(rho * beta.cos(), y, -rho * beta.sin());
            pose().transform_point(&pl)
        })
        .collect()
}

/// Max errors (φ/r, n, ∇²φ·r, ∂uv/∂p, ∂²uv/∂p²·r, frame, W·r) of the mesh against the
/// cylinder (finite differences of the analytic chart for the chart derivatives).
fn query_errors(mesh: &Mesh, cyl: &Cylinder, points: &[Vector3<f64>]) -> [f64; 7] {
    let mut err = [0.0f64; 7];
    let (mut sm, mut sc) = (SurfacePoint::default(), SurfacePoint::default());
    for p in points {
        mesh.query(p, &mut sm).unwrap();
        cyl.query(p, &mut sc).unwrap();
        err[0] = err[0].max((sm.phi - sc.phi).abs() / R);
        err[1] = err[1].max((sm.normal - sc.normal).norm());
        err[2] = err[2].max((sm.hessian - sc.hessian).norm() * R);

        // chart gradient and Hessian by central differences of the analytic chart
        let mut dfd = nalgebra::Matrix2x3::zeros();
        let mut hfd = [Matrix3::zeros(); 2];
        let (e1, e2) = (1e-6, 1e-4);
        for j in 0..3 {
            let dj = Vector3::ith(j, 1.0);
            let g = (chart_exact(cyl, &(p + dj * e1)) - chart_exact(cyl, &(p - dj * e1))) / (2.0 * e1);
            dfd.set_column(j, &g);
            for k in 0..3 {
                let dk = Vector3::ith(k, 1.0);
                let f = |q: Vector3<f64>| chart_exact(cyl, &q);
                let h = (f(p + dj * e2 + dk * e2) - f(p + dj * e2 - dk * e2) - f(p - dj * e2 + dk * e2)
                    + f(p - dj * e2 - dk * e2))
                    / (4.0 * e2 * e2);
                hfd[0][(j, k)] = h[0];
                hfd[1][(j, k)] = h[1];
            }
        }
        err[3] = err[3].max((sm.duv_dp - dfd).norm());
        err[4] = err[4].max(((sm.d2uv_dp2[0] - hfd[0]).norm() + (sm.d2uv_dp2[1] - hfd[1]).norm()) * R);

        // frame: on this patch local X projects on e_β, so the frames coincide
        let frame = (sm.tangent_u - sc.tangent_u).norm().max((sm.tangent_v - sc.tangent_v).norm());
        err[5] = err[5].max(frame);
        err[6] = err[6].max((sm.frame_rate - sc.frame_rate).norm() * R);
    }
    err
}

#[test]
fn query_matches_cylinder() {
    let cyl = Cylinder::new(R, HH, pose()).unwrap();
    let points = sample_points(400);
    let errs: Vec<[f64; 7]> = RES.iter().map(|&n| query_errors(&patch(n), &cyl, &points)).collect();
    println!("queries at 400 random points (max errors):");
    println!("| N | φ/r | n | ∇²φ·r | ∂uv/∂p | ∂²uv/∂p²·r | frame | W·r |");
    for (n, e) in RES.iter().zip(&errs) {
        println!(
            "| {n} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} | {:.2e} |",
            e[0], e[1], e[2], e[3], e[4], e[5], e[6]
        );
    }
    for k in 0..7 {
        for w in errs.windows(2) {
            assert!(w[1][k] < w[0][k], "error {k} does not shrink: {errs:?}");
        }
    }
    let fine = errs[2];
    assert!(fine[0] < 1e-3 && fine[1] < 0.02 && fine[2] < 0.05, "{fine:?}");
}

#[test]
fn chart_acceleration_along_a_surface_curve() {
    // p(t) on the cylinder (β = β₀ + ω t, y = y₀ + w t): d²uv/dt² (central differences of the
    // analytic chart) = ∂uv/∂p p̈ + (ṗᵀH_u ṗ, ṗᵀH_v ṗ) from the mesh; the quadratic term does
    // not vanish for this tangent motion (it is −n_x ṗᵀ∇²φṗ in the chart)
    let mesh = patch(32);
    let cyl = Cylinder::new(R, HH, pose()).unwrap();
    let curve = |t: f64| {
        let (beta, y) = (-FRAC_PI_2 + 0.2 + 3.0 * t, 0.01 + 0.5 * t);
        pose().transform_point(&Vector3::new(R * beta.cos(), y, -R * beta.sin()))
    };
    let mut sp = SurfacePoint::default();
    let mut worst: f64 = 0.0;
    let mut quad_term: f64 = 0.0;
    for k in 0..10 {
        let t = 0.01 * k as f64 - 0.05;
        let h = 1e-4;
        let (pm, p0, pp) = (curve(t - h), curve(t), curve(t + h));
        let pd = (pp - pm) / (2.0 * h);
        let pdd = (pp - p0 * 2.0 + pm) / (h * h);
        let uvdd = (chart_exact(&cyl, &pp) - chart_exact(&cyl, &p0) * 2.0 + chart_exact(&cyl, &pm)) / (h * h);
        mesh.query(&p0, &mut sp).unwrap();
        let quad = Vector2::new(pd.dot(&(sp.d2uv_dp2[0] * pd)), pd.dot(&(sp.d2uv_dp2[1] * pd)));
        let pred = sp.duv_dp * pdd + quad;
        worst = worst.max((pred - uvdd).norm() / uvdd.norm());
        quad_term = quad_term.max(quad.norm() / uvdd.norm());
    }
    println!(
        "surface curve: relative chart-acceleration error {worst:.2e}, quadratic term share {quad_term:.2}"
    );
    assert!(worst < 0.02, "{worst}");
    assert!(quad_term > 0.1, "{quad_term}");
}

// ---- (c) flat mesh ---------------------------------------------------------------------------

fn flat_grid(n: usize, half: f64, pose: Se3) -> Mesh {
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let x = -half + 2.0 * half * i as f64 / n as f64;
            let y = -half + 2.0 * half * j as f64 / n as f64;
            v.push(Vector3::new(x, y, 0.0));
        }
    }
    let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    Mesh::new(v, t, pose).unwrap()
}

#[test]
fn flat_mesh_is_a_plane() {
    let pose = pose();
    let rt = pose.rotation.transpose();
    let z = pose.rotation.column(2).into_owned();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut sp = SurfacePoint::default();
    for mesh in [flat_grid(1, 0.2, pose), flat_grid(5, 0.2, pose)] {
        for s in mesh.vertex_shape_operators() {
            assert!(s.norm() < 1e-12);
        }
        for _ in 0..100 {
            let pl = Vector3::new(
                rng.random_range(-0.18..0.18),
                rng.random_range(-0.18..0.18),
                rng.random_range(-0.1..0.1),
            );
            let p = pose.transform_point(&pl);
            mesh.query(&p, &mut sp).unwrap();
            assert!((sp.phi - pl.z).abs() < 1e-12, "φ {} vs height {}", sp.phi, pl.z);
            assert!((sp.normal - z).norm() < 1e-12);
            assert!(sp.hessian.norm() < 1e-12);
            assert!((sp.uv - Vector2::new(pl.x, pl.y)).norm() < 1e-12);
            assert!((sp.duv_dp - rt.fixed_rows::<2>(0)).norm() < 1e-12);
            assert!(sp.d2uv_dp2[0].norm() < 1e-12 && sp.d2uv_dp2[1].norm() < 1e-12);
            assert!(sp.frame_rate.norm() < 1e-12);
            assert!((sp.tangent_u - pose.rotation.column(0)).norm() < 1e-12);
            assert!((sp.closest - (p - z * pl.z)).norm() < 1e-12);
        }
    }
    assert_eq!(mesh_kind(), "mesh");
}

fn mesh_kind() -> &'static str {
    let m = flat_grid(1, 0.1, Se3::identity());
    assert_eq!(m.coordinate_scale(), [1.0, 1.0]);
    m.kind()
}

// ---- (d) errors ------------------------------------------------------------------------------

fn quad() -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    (
        vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}

#[test]
fn construction_errors() {
    let id = Se3::identity;
    let (v, t) = quad();

    // empty
    assert!(bad_mesh_message(Mesh::new(vec![], vec![], id())).contains("no vertices"));
    assert!(bad_mesh_message(Mesh::new(v.clone(), vec![], id())).contains("no triangles"));

    // nan vertex
    let mut vn = v.clone();
    vn[1].y = f64::NAN;
    let msg = bad_mesh_message(Mesh::new(vn, t.clone(), id()));
    assert!(msg.contains("vertex 1") && msg.contains("not finite"), "{msg}");

    // index out of range, repeated index
    let msg = bad_mesh_message(Mesh::new(v.clone(), vec![[0, 1, 7]], id()));
    assert!(msg.contains("triangle 0") && msg.contains("vertex 7"), "{msg}");
    let msg = bad_mesh_message(Mesh::new(v.clone(), vec![[0, 1, 2], [2, 3, 2]], id()));
    assert!(msg.contains("triangle 1") && msg.contains("degenerate"), "{msg}");

    // degenerate (collinear) triangle
    let mut vd = v.clone();
    vd.push(Vector3::new(2.0, 0.0, 0.0));
    let msg = bad_mesh_message(Mesh::new(vd, vec![[0, 1, 2], [0, 1, 4]], id()));
    assert!(msg.contains("triangle 1") && msg.contains("degenerate"), "{msg}");

    // non-manifold: three triangles on edge (0, 2)
    let mut vm = v.clone();
    vm.push(Vector3::new(0.5, 0.5, 1.0));
    let msg = bad_mesh_message(Mesh::new(vm, vec![[0, 1, 2], [0, 2, 3], [2, 0, 4]], id()));
    assert!(msg.contains("edge (0, 2)") && msg.contains("non-manifold"), "{msg}");

    // inconsistent orientation: the second triangle reversed
    let msg = bad_mesh_message(Mesh::new(v.clone(), vec![[0, 1, 2], [0, 3, 2]], id()));
    assert!(msg.contains("triangles 0 and 1") && msg.contains("orientation"), "{msg}");

    // a two-sided sheet: normals cancel
    let msg = bad_mesh_message(Mesh::new(v.clone(), vec![[0, 1, 2], [0, 2, 1]], id()));
    assert!(msg.contains("cancel"), "{msg}");

    // bad pose
    let mut p = id();
    p.rotation[(0, 0)] = 2.0;
    assert!(matches!(Mesh::new(v.clone(), t.clone(), p), Err(ConstraintError::InvalidGeometry { .. })));
    p.translation.x = f64::INFINITY;
    assert!(matches!(Mesh::new(v.clone(), t.clone(), p), Err(ConstraintError::NonFinite { .. })));

    // bad cylinder patches
    for r in [
        Mesh::cylinder_patch(-1.0, 1.0, (0.0, 1.0), 4, 4, id()),
        Mesh::cylinder_patch(1.0, 1.0, (1.0, 0.0), 4, 4, id()),
        Mesh::cylinder_patch(1.0, 1.0, (0.0, 7.0), 4, 4, id()),
        Mesh::cylinder_patch(1.0, 1.0, (0.0, 1.0), 0, 4, id()),
    ] {
        assert!(matches!(r, Err(ConstraintError::InvalidGeometry { .. })), "{r:?}");
    }

    // a full tube closes its seam
    let tube = Mesh::cylinder_patch(R, HH, (0.0, std::f64::consts::TAU), 16, 4, id()).unwrap();
    assert_eq!(tube.vertices().len(), 16 * 5);
    let interior = tube.boundary_vertices().iter().filter(|&&b| !b).count();
    assert_eq!(interior, 16 * 3);
}

#[test]
fn query_errors_are_typed() {
    let mesh = patch(8);
    let mut sp = SurfacePoint::default();

    // far point: beyond the bounding-box diagonal
    let far = pose().transform_point(&Vector3::new(0.0, 0.0, 10.0));
    match mesh.query(&far, &mut sp) {
        Err(ConstraintError::TooFar { surface: "mesh", distance, max }) => {
            assert!(distance > max && (max - mesh.max_distance()).abs() < 1e-15)
        }
        other => panic!("expected TooFar, got {other:?}"),
    }

    // explicit reach
    let near = pose().transform_point(&Vector3::new(0.0, 0.0, 1.2 * R));
    mesh.query(&near, &mut sp).unwrap();
    let short = mesh.clone().with_max_distance(0.1 * R);
    assert!(matches!(short.query(&near, &mut sp), Err(ConstraintError::TooFar { .. })));

    // behind the axis: past the focal line (1 + φκ < 0)
    let deep = pose().transform_point(&Vector3::new(0.0, 0.0, -0.5 * R));
    match mesh.query(&deep, &mut sp) {
        Err(ConstraintError::TooFar { distance, max, .. }) => {
            assert!(distance > max && (max - R).abs() < 0.05 * R)
        }
        other => panic!("expected TooFar at the focal line, got {other:?}"),
    }

    // non-finite query point
    let nan = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(mesh.query(&nan, &mut sp), Err(ConstraintError::NonFinite { what: "p", .. })));
}

#[test]
fn mesh_is_send_sync_debug() {
    fn check<T: Send + Sync + std::fmt::Debug>(_: &T) {}
    let mesh = patch(4);
    check(&mesh);
    let s = format!("{mesh:?}");
    assert!(s.contains("triangles: 32"), "{s}");
}

// ---- irregular meshes ------------------------------------------------------------------------

/// The patch on an N × N grid with smooth grading (`grade`) and random interior jitter
/// (`jitter`, a fraction of the spacing), vertices kept on the cylinder.
fn irregular_patch(n: usize, grade: f64, jitter: f64, normals: VertexNormals) -> Mesh {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let tau = std::f64::consts::TAU;
    let warp = |s: f64| s + grade * (tau * s).sin() / tau;
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let mut s = warp(i as f64 / n as f64);
            let mut t = warp(j as f64 / n as f64);
            if i > 0 && i < n {
                s += jitter / n as f64 * rng.random_range(-1.0..1.0);
            }
            if j > 0 && j < n {
                t += jitter / n as f64 * rng.random_range(-1.0..1.0);
            }
            let beta = BETA.0 + (BETA.1 - BETA.0) * s;
            v.push(Vector3::new(R * beta.cos(), -HH + 2.0 * HH * t, -R * beta.sin()));
        }
    }
    let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    Mesh::new_with_normals(v, t, pose(), normals).unwrap()
}

#[test]
fn irregular_meshes() {
    let cyl = Cylinder::new(R, HH, pose()).unwrap();
    let points = sample_points(400);
    println!("irregular patches: curvature ‖ΔS‖·r (interior vertices) | ∇²φ·r (queries)");
    println!("| mesh | ‖ΔS‖ N=8 | ∇²φ N=8 | ‖ΔS‖ N=16 | ∇²φ N=16 | ‖ΔS‖ N=32 | ∇²φ N=32 |");
    let cases = [
        ("graded, area-weighted", 0.3, 0.0, VertexNormals::AreaWeighted),
        ("jittered ±20 %, area-weighted", 0.0, 0.2, VertexNormals::AreaWeighted),
        ("jittered ±20 %, quadric fit", 0.0, 0.2, VertexNormals::QuadricFit),
    ];
    for (name, grade, jitter, normals) in cases {
        let errs: Vec<(f64, f64)> = RES
            .iter()
            .map(|&n| {
                let m = irregular_patch(n, grade, jitter, normals);
                (curvature_errors(&m)[2], query_errors(&m, &cyl, &points)[2])
            })
            .collect();
        let row: Vec<String> = errs.iter().map(|(c, q)| format!("{c:.2e} | {q:.2e}")).collect();
        println!("| {name} | {} |", row.join(" | "));
        let converges = errs.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 < w[0].1);
        if normals == VertexNormals::AreaWeighted && jitter > 0.0 {
            // first-order normals: the curvature error stalls (documented limitation)
            assert!(errs.iter().all(|e| e.0 < 0.5), "{errs:?}");
        } else {
            assert!(converges && errs[2].0 < 0.02, "{name}: {errs:?}");
        }
    }
}

#[test]
fn point_at_inverts_the_projection_chart() {
    use constraints::Surface;
    let pose = rbd::Se3::from_xyz_rpy([0.2, 0.0, 0.4], [0.1, 0.0, 0.3]);
    let m = constraints::Mesh::cylinder_patch(
        0.1,
        0.08,
        (-std::f64::consts::FRAC_PI_2 - 0.6, -std::f64::consts::FRAC_PI_2 + 0.6),
        32,
        16,
        pose,
    )
    .unwrap();
    let mut sp = constraints::SurfacePoint::default();
    for uv in [[0.0, 0.0], [0.03, -0.02], [-0.05, 0.06]] {
        let uv = nalgebra::Vector2::new(uv[0], uv[1]);
        let p = m.point_at(&uv).unwrap();
        m.query(&p, &mut sp).unwrap();
        assert!(sp.phi.abs() < 1e-9 && (sp.uv - uv).amax() < 1e-9, "{uv:?}: φ {} uv {:?}", sp.phi, sp.uv);
    }
    assert!(matches!(
        m.point_at(&nalgebra::Vector2::new(1.0, 0.0)).unwrap_err(),
        constraints::ConstraintError::OutsideSurface { .. }
    ));
}
