//! The per-vertex estimators of a mesh, computed once when it is built: unit vertex normals
//! (area-weighted, then the quadric fit on the 2-ring) and vertex shape operators
//! (Rusinkiewicz 2004, with corner Voronoi areas). The methods and their measured accuracy are
//! in the [`crate::mesh`] docs.

use nalgebra::{Matrix2, Matrix3, Matrix3x2, SMatrix, SVector, Vector3};

use super::{VertexNormals, bad, corners};
use crate::error::Result;

/// Largest correction of a boundary normal by the quadric fit (cos 30°).
const FIT_MAX_TURN_COS: f64 = 0.866_025_403_784_438_6;

/// Relative eigenvalue floor of the quadric-fit normal equations.
const FIT_RCOND: f64 = 1e-10;

/// Area-weighted unit vertex normals n_v ∝ Σ (x1 − x0) × (x2 − x0) over the triangles around
/// each vertex, and whether a triangle uses each vertex (unused vertices keep a zero normal).
pub(super) fn area_weighted_normals(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> Result<(Vec<Vector3<f64>>, Vec<bool>)> {
    let nv = vertices.len();
    let mut used = vec![false; nv];
    let mut normals = vec![Vector3::zeros(); nv];
    for tri in triangles {
        let [x0, x1, x2] = corners(vertices, tri);
        let fnrm = (x1 - x0).cross(&(x2 - x0));
        for &i in tri {
            normals[i as usize] += fnrm;
            used[i as usize] = true;
        }
    }
    for (i, n) in normals.iter_mut().enumerate() {
        if !used[i] {
            continue;
        }
        let len = n.norm();
        if len == 0.0 || !len.is_finite() {
            return Err(bad(format!("vertex {i}: the normals of its triangles cancel")));
        }
        *n /= len;
    }
    Ok((normals, used))
}

/// The quadric fit on the 2-ring applied to `normals`: at the boundary vertices (where the
/// one-sided average is biased) for [`VertexNormals::AreaWeighted`], at every used vertex for
/// [`VertexNormals::QuadricFit`]; a vertex whose fit is unreliable keeps its normal.
pub(super) fn fitted_normals(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    normals: &[Vector3<f64>],
    used: &[bool],
    boundary: &[bool],
    estimator: VertexNormals,
) -> Vec<Vector3<f64>> {
    let nv = vertices.len();
    let neighbours = neighbour_lists(nv, triangles);
    let mut ring: Vec<u32> = Vec::new();
    let mut fitted = normals.to_vec();
    for i in 0..nv {
        let fit = match estimator {
            VertexNormals::AreaWeighted => boundary[i],
            VertexNormals::QuadricFit => true,
        };
        if !(fit && used[i]) {
            continue;
        }
        two_ring(i, &neighbours, &mut ring);
        if let Some(n) = fit_normal(&vertices[i], &normals[i], &ring, vertices) {
            fitted[i] = n;
        }
    }
    fitted
}

/// The vertex shape operators S_v (Rusinkiewicz 2004): each face's tensor rotated onto the
/// vertex normal and accumulated with the corner's mixed Voronoi area, then averaged,
/// projected on the tangent plane and symmetrised (S_v n_v = 0). Zero for unused vertices.
pub(super) fn shape_operators(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    normals: &[Vector3<f64>],
    used: &[bool],
) -> Result<Vec<Matrix3<f64>>> {
    let nv = vertices.len();
    let mut shape = vec![Matrix3::zeros(); nv];
    let mut area = vec![0.0; nv];
    for (t, tri) in triangles.iter().enumerate() {
        let s_f = face_shape_operator(vertices, normals, tri)
            .ok_or_else(|| bad(format!("triangle {t} {tri:?}: singular curvature fit")))?;
        let [x0, x1, x2] = corners(vertices, tri);
        let n_f = (x1 - x0).cross(&(x2 - x0)).normalize();
        let w = corner_areas(&x0, &x1, &x2);
        for (k, &i) in tri.iter().enumerate() {
            let i = i as usize;
            // rotate the face tensor so that its normal is the vertex normal
            let rot = rotation_between(&n_f, &normals[i]).ok_or_else(|| {
                bad(format!("triangle {t} {tri:?} folds back against the normal of vertex {i}"))
            })?;
            shape[i] += rot * s_f * rot.transpose() * w[k];
            area[i] += w[k];
        }
    }
    for i in 0..nv {
        if !used[i] {
            continue;
        }
        if area[i].is_nan() || area[i] <= 0.0 {
            return Err(bad(format!("vertex {i}: zero Voronoi area")));
        }
        // average, project on the tangent plane, symmetrise
        let p = Matrix3::identity() - normals[i] * normals[i].transpose();
        let s = p * (shape[i] / area[i]) * p;
        shape[i] = (s + s.transpose()) * 0.5;
    }
    Ok(shape)
}

/// Sorted neighbour lists of every vertex.
fn neighbour_lists(nv: usize, triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut nb = vec![Vec::new(); nv];
    for tri in triangles {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            nb[a as usize].push(b);
            nb[b as usize].push(a);
        }
    }
    for l in &mut nb {
        l.sort_unstable();
        l.dedup();
    }
    nb
}

/// Neighbours of valence above this add themselves but not their own neighbours to a 2-ring
/// (see [`two_ring`]).
pub(super) const MAX_EXPANDED_VALENCE: usize = 64;

/// The vertices within two edges of `i`, without `i`; a neighbour `j` with more than
/// [`MAX_EXPANDED_VALENCE`] neighbours adds itself only. Without that bound the rim of a fan
/// (a CAD cap: one centre vertex in k triangles) has 2-rings of k vertices each, and the fits
/// cost O(k²): 20,000 fan triangles took 21 s, 80,000 took 471 s. With it every 2-ring costs
/// at most (valence of `i`) × 65 entries, so the fits are linear in the triangles. Meshes whose
/// valences are all at most 64 (every regular or remeshed mesh) get exactly the full 2-ring.
fn two_ring(i: usize, nb: &[Vec<u32>], ring: &mut Vec<u32>) {
    ring.clear();
    for &j in &nb[i] {
        ring.push(j);
        let far = &nb[j as usize];
        if far.len() <= MAX_EXPANDED_VALENCE {
            ring.extend_from_slice(far);
        }
    }
    ring.sort_unstable();
    ring.dedup();
    ring.retain(|&j| j as usize != i);
}

/// A unit vector perpendicular to the unit vector `n`.
fn perpendicular(n: &Vector3<f64>) -> Vector3<f64> {
    let seed = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    (seed - n * n.dot(&seed)).normalize()
}

/// Normal of the least-squares quadric height field ζ = dξ + eη + aξ² + bξη + cη² through the
/// vertex `x0`, in the frame of its first-guess normal `n0`; `None` if unreliable.
fn fit_normal(
    x0: &Vector3<f64>,
    n0: &Vector3<f64>,
    ring: &[u32],
    vertices: &[Vector3<f64>],
) -> Option<Vector3<f64>> {
    if ring.len() < 5 {
        return None;
    }
    let t1 = perpendicular(n0);
    let t2 = n0.cross(&t1);

    // scale the coordinates to O(1) for conditioning
    let scale = ring.iter().map(|&j| (vertices[j as usize] - x0).norm()).fold(0.0, f64::max);
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }

    // normal equations of the 5-parameter fit
    let mut ata = SMatrix::<f64, 5, 5>::zeros();
    let mut atb = SVector::<f64, 5>::zeros();
    for &j in ring {
        let d = (vertices[j as usize] - x0) / scale;
        let (xi, eta, zeta) = (t1.dot(&d), t2.dot(&d), n0.dot(&d));
        let row = SVector::<f64, 5>::new(xi, eta, xi * xi, xi * eta, eta * eta);
        ata += row * row.transpose();
        atb += row * zeta;
    }

    // solve by eigen-decomposition, refusing ill-conditioned fits
    let eig = ata.symmetric_eigen();
    let lmax = eig.eigenvalues.max();
    let lmin = eig.eigenvalues.min();
    if !(lmax > 0.0 && lmin > FIT_RCOND * lmax) {
        return None;
    }
    let y = eig.eigenvectors.transpose() * atb;
    let y = y.component_div(&eig.eigenvalues);
    let coef = eig.eigenvectors * y;

    // n ∝ n0 − ∂ζ/∂ξ t1 − ∂ζ/∂η t2 at the vertex
    let n = (n0 - t1 * coef[0] - t2 * coef[1]).normalize();
    (n.iter().all(|c| c.is_finite()) && n.dot(n0) >= FIT_MAX_TURN_COS).then_some(n)
}

/// Rusinkiewicz's per-face second fundamental form, embedded as a 3 × 3 tensor in the face
/// plane: least squares of II (e·t, e·b) = (Δn·t, Δn·b) over the three edges.
fn face_shape_operator(
    vertices: &[Vector3<f64>],
    normals: &[Vector3<f64>],
    tri: &[u32; 3],
) -> Option<Matrix3<f64>> {
    let [x0, x1, x2] = corners(vertices, tri);
    let nv = [normals[tri[0] as usize], normals[tri[1] as usize], normals[tri[2] as usize]];

    // edges opposite each corner, face frame (t, b, n)
    let e = [x2 - x1, x0 - x2, x1 - x0];
    let t = e[0].normalize();
    let n = e[0].cross(&e[1]).normalize();
    let b = n.cross(&t);

    // normal equations of the 6 × 3 system in (e, f, g)
    let mut w = Matrix3::zeros();
    let mut m = Vector3::zeros();
    for j in 0..3 {
        let u = e[j].dot(&t);
        let v = e[j].dot(&b);
        w[(0, 0)] += u * u;
        w[(0, 1)] += u * v;
        w[(2, 2)] += v * v;
        // normal difference along edge j: from corner j+1 to corner j+2
        let dn = nv[(j + 2) % 3] - nv[(j + 1) % 3];
        let (dnu, dnv) = (dn.dot(&t), dn.dot(&b));
        m[0] += dnu * u;
        m[1] += dnu * v + dnv * u;
        m[2] += dnv * v;
    }
    w[(1, 1)] = w[(0, 0)] + w[(2, 2)];
    w[(1, 2)] = w[(0, 1)];
    w[(1, 0)] = w[(0, 1)];
    w[(2, 1)] = w[(1, 2)];
    let fff = w.cholesky()?.solve(&m);

    // S_f = [t b] II [t b]ᵀ
    let tb = Matrix3x2::from_columns(&[t, b]);
    let ii = Matrix2::new(fff[0], fff[1], fff[1], fff[2]);
    let s = tb * ii * tb.transpose();
    s.iter().all(|c| c.is_finite()).then_some(s)
}

/// Mixed Voronoi areas of the three corners (Meyer et al. 2003; trimesh2 `need_pointareas`).
fn corner_areas(x0: &Vector3<f64>, x1: &Vector3<f64>, x2: &Vector3<f64>) -> [f64; 3] {
    let e = [x2 - x1, x0 - x2, x1 - x0];
    let area = 0.5 * e[0].cross(&e[1]).norm();
    let l2 = [e[0].norm_squared(), e[1].norm_squared(), e[2].norm_squared()];
    let ew =
        [l2[0] * (l2[1] + l2[2] - l2[0]), l2[1] * (l2[2] + l2[0] - l2[1]), l2[2] * (l2[0] + l2[1] - l2[2])];
    let mut ca = [0.0; 3];
    if ew[0] <= 0.0 {
        // obtuse at corner 0
        ca[1] = -0.25 * l2[2] * area / e[0].dot(&e[2]);
        ca[2] = -0.25 * l2[1] * area / e[0].dot(&e[1]);
        ca[0] = area - ca[1] - ca[2];
    } else if ew[1] <= 0.0 {
        // obtuse at corner 1
        ca[2] = -0.25 * l2[0] * area / e[1].dot(&e[0]);
        ca[0] = -0.25 * l2[2] * area / e[1].dot(&e[2]);
        ca[1] = area - ca[2] - ca[0];
    } else if ew[2] <= 0.0 {
        // obtuse at corner 2
        ca[0] = -0.25 * l2[1] * area / e[2].dot(&e[1]);
        ca[1] = -0.25 * l2[0] * area / e[2].dot(&e[0]);
        ca[2] = area - ca[0] - ca[1];
    } else {
        // acute: true Voronoi areas
        let s = 0.5 * area / (ew[0] + ew[1] + ew[2]);
        for j in 0..3 {
            ca[j] = s * (ew[(j + 1) % 3] + ew[(j + 2) % 3]);
        }
    }
    ca
}

/// The minimal rotation taking the unit vector `a` to the unit vector `b`; `None` if they are
/// (nearly) opposite.
fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let c = a.dot(b);
    if c.is_nan() || 1.0 + c <= 1e-9 {
        return None;
    }
    let k = a.cross(b).cross_matrix();
    Some(Matrix3::identity() + k + k * k / (1.0 + c))
}
