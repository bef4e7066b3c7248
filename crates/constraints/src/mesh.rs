//! Triangle-mesh surfaces (curved parts given as a mesh): a parry `TriMesh` carrying smooth
//! per-vertex normals and per-vertex curvature tensors, so that φ, n and ∇²φ are continuous
//! across faces, as in Dyck, Sachtler, Klodmann, Albu-Schäffer, *Impedance control on arbitrary
//! surfaces for ultrasound scanning using discrete differential geometry*, IEEE RA-L 7(3) 2022
//! (cited by Iskandar et al., RA-L 2023).
//!
//! # Estimators (built once, in [`Mesh::new`])
//! - **Vertex normals** n_v ([`VertexNormals`]): [`Mesh::new`] uses the quadric fit below at
//!   every vertex ([`VertexNormals::QuadricFit`]); the alternative
//!   [`VertexNormals::AreaWeighted`] is the area-weighted average of the face normals, n_v ∝ Σ_f (x₁ − x₀) × (x₂ − x₀) over the triangles f around v.
//!   The outward side is the side the triangle normals point to (counter-clockwise vertex order
//!   seen from outside).
//!   *Open boundaries:* the one-sided average at a boundary vertex is tilted by about half the
//!   angle between neighbouring faces, and through the normal differences this biases the
//!   curvature of the first interior ring by O(1) (27 % of 1/r on the cylinder grid below, at
//!   every resolution: measured with the fit disabled). Boundary vertex normals are therefore
//!   replaced by the normal of a least-squares quadric height field
//!   ζ = dξ + eη + aξ² + bξη + cη² fitted to the vertex's 2-ring, in the tangent frame of its
//!   area-weighted normal (n ∝ n_v − d t₁ − e t₂). The fit is skipped (area-weighted normal
//!   kept) with fewer than 5 neighbours, an ill-conditioned system, or a correction above 30°.
//!   [`VertexNormals::QuadricFit`] ([`Mesh::new_with_normals`]) uses the fit at every vertex:
//!   the same accuracy on uniform grids, and the only choice that converges on irregular
//!   meshes (second table).
//! - **Vertex curvature** (shape operator) S_v: Rusinkiewicz, *Estimating curvatures and their
//!   derivatives on triangle meshes*, 3DPVT 2004 (his trimesh2 `need_curvatures`). Per face, in
//!   the face frame (t_f along an edge, n_f the face normal, b_f = n_f × t_f), the second
//!   fundamental form II_f = \[\[e f\]\[f g\]\] is the least-squares solution of
//!   II_f (eᵢ·t_f, eᵢ·b_f)ᵀ = (Δnᵢ·t_f, Δnᵢ·b_f)ᵀ over the three edges eᵢ, where Δnᵢ is the
//!   difference of the vertex normals along eᵢ (6 equations, 3 unknowns). It is embedded as the
//!   3 × 3 tensor S_f = \[t_f b_f\] II_f \[t_f b_f\]ᵀ, rotated by the minimal rotation taking n_f
//!   to n_v (his `rotate_coord_sys` + `proj_curv`), and accumulated at each corner with the
//!   corner's mixed Voronoi area (Meyer, Desbrun, Schröder, Barr 2003, as in trimesh2), divided
//!   by the vertex's total area, projected S_v ← P S_v P (P = I − n_v n_vᵀ, so S_v n_v = 0) and
//!   symmetrised. Sign: dn = S dx, so a convex outward surface has positive curvature (a
//!   cylinder seen from outside: S = e_β e_βᵀ / r, the analytic ∇²φ on the surface).
//!
//! # Query at a point p (no allocation)
//! 1. p in the mesh frame; closest point c on the faceted mesh (parry, `solid = false`), its
//!    triangle and barycentric coordinates b.
//! 2. Smooth normal n = normalise(Σ bᵢ n_vᵢ); signed distance φ = nᵀ(p − c), the distance
//!    *along the smooth normal*, positive outside (on a face interior it is the Euclidean
//!    distance times the cosine between n and the face normal; it keeps the sign continuous
//!    across edges and vertices, where p − c is not along any face normal).
//! 3. S = P (Σ bᵢ S_vᵢ) P on the tangent plane of n (symmetrised), principal curvatures κ₁, κ₂.
//! 4. ∇²φ = S (I + φS)⁻¹ on the tangent plane (the Hessian of the distance to a surface with
//!    shape operator S at its foot point; cylinder: (1/r)/(1 + φ/r) = 1/ρ). If 1 + φκ ≤ 10⁻⁶
//!    for a principal curvature κ, p is at or beyond a focal point (the centre of curvature)
//!    and the query fails with [`ConstraintError::TooFar`] { distance: |φ|, max: 1/|κ| }.
//! 5. Tangent frame: t_u = normalised projection of the mesh frame's local +X on the tangent
//!    plane, or of local +Y when |n · X| > 0.99 (the frame then **jumps** by up to 90° about n:
//!    keep such parts oriented so that the normal stays away from ±X), t_v = n × t_u.
//! 6. Coordinates (u, v) = the local (x, y) of c: a projection chart, good for height-field-like
//!    parts seen along local Z (not injective where the part folds over itself in z);
//!    [`Surface::coordinate_scale`] = \[1, 1\] (they are lengths).
//!
//! # Derivatives and their approximations
//! All use the smooth model n(p), S(p) above and neglect the derivative of the curvature
//! estimate, i.e. they assume a *parallel* shape operator along the surface (∇S = 0, exact for
//! planes, spheres and cylinders). Under it the third derivative of φ is
//! ∂ₖ(∇²φ)ᵢⱼ = −(nᵢ (∇²φ)²ⱼₖ + nⱼ (∇²φ)²ᵢₖ + nₖ (∇²φ)²ᵢⱼ) (tangent-plane rotation plus the
//! Riccati term ∂(∇²φ)/∂φ = −(∇²φ)²).
//! - ṅ = ∇²φ ṗ. The interpolated normal field is only piecewise smooth; its true derivative
//!   differs from ∇²φ ṗ by the interpolation error (O(h) across faces).
//! - ∂(u, v)/∂p = rows 0, 1 of ∂c/∂p = I − nnᵀ − φ∇²φ, from c(p) = p − φ(p) n(p). (The faceted
//!   closest point actually moves with the face projection I − n_f n_fᵀ.)
//! - ∂²c_k/∂p² = −(n_k G + g_k nᵀ + n g_kᵀ), with G = ∇²φ − φ(∇²φ)² and g_k its k-th column; so
//!   ṗᵀ H_k ṗ = −n_k ṗᵀGṗ − 2 (g_kᵀṗ)(nᵀṗ). On the surface (φ = 0) for a tangent ṗ this is
//!   −n_k ṗᵀ∇²φ ṗ, the normal (centripetal) acceleration seen in the chart: it vanishes only where
//!   n ⟂ local axis k (e.g. for u, where the surface is level in x), not for every tangent motion.
//! - Frame rate W: with e the chosen axis (X or Y) and s = |Pe|,
//!   ω = n × ṅ − (nᵀe/s)(t_vᵀṅ) n, so W = (\[n\]× − (nᵀe/s) n t_vᵀ) ∇²φ (the second term is the
//!   rotation about n that keeps t_u on the projection of e); exact for the construction given
//!   ṅ = ∇²φ ṗ. On a cylinder patch with local X along e_β it is the analytic a e_βᵀ/ρ.
//!
//! # Measured convergence (measured by `tests/mesh.rs`)
//! Cylinder patch r = 0.1 m, β ∈ −π/2 ± π/4 (normal about local +Z), |y| ≤ 0.08 m, N × N
//! segments (uniform grid, each quad split along one diagonal). Curvature: max over interior
//! (non-boundary) vertices of |κ_across − 1/r| · r, |κ_along| · r and the full tensor error
//! ‖S_v − e_β e_βᵀ/r‖ · r. Queries: 400 random points with ρ ∈ r (1 ± 0.3) over the middle 60 %
//! of the patch; max errors of φ (relative to r), n, ‖∇²φ − ∇²φ_cyl‖ · r.
//!
//! | N  | κ_across · r | κ_along · r | ‖ΔS‖ · r | φ / r   | n       | ∇²φ · r |
//! |----|---------|---------|---------|---------|---------|---------|
//! | 8  | 6.15e-3 | 5.49e-3 | 9.01e-3 | 4.82e-3 | 2.68e-2 | 5.56e-2 |
//! | 16 | 1.53e-3 | 1.38e-3 | 2.24e-3 | 1.20e-3 | 1.30e-2 | 2.54e-2 |
//! | 32 | 3.82e-4 | 3.45e-4 | 5.60e-4 | 3.01e-4 | 6.37e-3 | 1.23e-2 |
//!
//! The curvature is second order; all of its error sits on the ring next to the boundary: on a
//! uniform grid the estimate is exact (≤ 2e-14) two rings in and further, since the normals are
//! radial by symmetry and Δn = (circumferential part of the edge)/r holds exactly along every
//! edge. φ is second order. On the surface (ρ = r) n is third order (1.8e-4, 2.3e-5, 2.9e-6)
//! and ∇²φ · r second order (1.4e-2, 3.6e-3, 9.0e-4). Off the surface n, ∇²φ and everything
//! derived from them (∂uv/∂p: 3.7e-2, 1.8e-2, 8.8e-3; ∂²uv/∂p² · r: 0.20, 0.09, 0.044 against
//! finite differences of the exact chart; W · r: 4.1e-2, 1.8e-2, 8.8e-3) are first order,
//! O(h |φ|/r): the faceted closest point is not the smooth one, so the normals are interpolated
//! at a point shifted along the face by ≈ |φ|/r times its offset from the face's centre.
//!
//! Irregular meshes (same patch; "graded": smooth non-uniform spacing s + 0.3 sin(2πs)/2π;
//! "jittered": interior vertices moved randomly by up to ±20 % of the spacing), ‖ΔS‖ · r:
//!
//! | mesh                      | N = 8   | N = 16  | N = 32  |
//! |---------------------------|---------|---------|---------|
//! | graded, area-weighted     | 1.13e-1 | 3.30e-2 | 1.12e-2 |
//! | jittered, area-weighted   | 1.82e-1 | 2.08e-1 | 2.50e-1 |
//! | jittered, quadric fit     | 1.01e-2 | 3.90e-3 | 6.80e-4 |
//!
//! With area-weighted normals the curvature error does **not** shrink on irregular meshes
//! (their normals are only first-order accurate, and the estimator differences them over one
//! edge); use [`VertexNormals::QuadricFit`] for meshes from CAD or scans.
//!
//! # Files
//! [`Mesh::from_file`] reads OBJ and STL files (binary or ASCII) and welds their duplicate
//! vertices first, so that the normals and curvatures are smooth across the file's triangles
//! ([`mod@file`]).
//!
//! # Limitations
//! - Beyond an open boundary the closest point lies on the boundary edge: φ is then only the
//!   normal component of p − c and the derivatives are those of the edge's smooth normal. Keep
//!   the tool inside the patch (or add margin triangles).
//! - Vertices shared by two otherwise separate fans ("bowties") pass the edge checks; their
//!   normal averages both fans.
//! - With [`VertexNormals::AreaWeighted`] normals the curvature does not converge on irregular
//!   meshes (table above); the default [`VertexNormals::QuadricFit`] does.
//! - The Hessian, frame rate and chart derivatives use the smooth model (interpolated n and S,
//!   ∇S = 0), not the exact derivatives of the piecewise interpolation.

use std::collections::HashMap;

pub mod file;

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, SMatrix, SVector, Vector2, Vector3};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use rbd::Se3;

use crate::error::{ConstraintError, Result, finite3};
use crate::geom;
use crate::surface::{Surface, SurfacePoint, to_world};

/// Surface kind for messages.
const KIND: &str = "mesh";

/// A triangle is degenerate when |e₁ × e₂| ≤ this × (longest edge)².
const DEGENERATE_TOL: f64 = 1e-12;

/// Above this |n · X| the tangent t_u is built from local +Y instead of +X.
const FRAME_SWITCH: f64 = 0.99;

/// Focal-point margin: 1 + φκ must stay above this.
const FOCAL_MARGIN: f64 = 1e-6;

/// Largest correction of a boundary normal by the quadric fit (cos 30°).
const FIT_MAX_TURN_COS: f64 = 0.866_025_403_784_438_6;

/// Relative eigenvalue floor of the quadric-fit normal equations.
const FIT_RCOND: f64 = 1e-10;

/// Vertex-normal estimator of [`Mesh::new_with_normals`] (the curvature estimate differences
/// these normals, so their accuracy sets its accuracy).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum VertexNormals {
    /// Area-weighted average of the face normals; boundary vertices use the quadric fit.
    /// The curvature converges on uniform and smoothly graded meshes, but these normals are
    /// only first-order accurate on irregular ones, where the curvature error then stalls.
    AreaWeighted,
    /// Normal of a least-squares quadric height field fitted to each vertex's 2-ring (falls
    /// back to the area-weighted normal where the fit is ill-conditioned or turns it by more
    /// than 30°). Second-order accurate on irregular meshes too: the default of [`Mesh::new`].
    #[default]
    QuadricFit,
}

/// A triangle mesh surface in a local frame placed in world by a pose, with smooth normals and
/// a curvature estimate (see the module docs for the estimators and approximations).
#[derive(Clone)]
pub struct Mesh {
    /// parry mesh in the local frame (BVH for closest points).
    trimesh: TriMesh,
    /// Placement of the mesh frame in world.
    pose: Se3,
    /// Vertices in the mesh frame \[m\].
    vertices: Vec<Vector3<f64>>,
    /// Triangles, counter-clockwise seen from outside.
    triangles: Vec<[u32; 3]>,
    /// Unit vertex normals in the mesh frame (zero for unused vertices).
    normals: Vec<Vector3<f64>>,
    /// Vertex shape operators S_v in the mesh frame \[1/m\] (S_v n_v = 0).
    shape: Vec<Matrix3<f64>>,
    /// Whether each vertex lies on an open boundary edge.
    boundary: Vec<bool>,
    /// Query points farther than this from the mesh are rejected \[m\].
    max_distance: f64,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .field("boundary_vertices", &self.boundary.iter().filter(|&&b| b).count())
            .field("pose", &self.pose)
            .field("max_distance", &self.max_distance)
            .finish()
    }
}

// ---------------------------------------------------------------------------------------------
// construction
// ---------------------------------------------------------------------------------------------

/// How the triangles use one undirected edge.
struct EdgeUse {
    /// First triangle using the edge.
    first: u32,
    /// Second triangle, if any.
    second: Option<u32>,
    /// Direction in the first triangle (true: from the smaller to the larger index).
    forward: bool,
}

impl Mesh {
    /// Build a mesh from `vertices` (mesh frame \[m\]) and `triangles` (vertex indices,
    /// counter-clockwise seen from the outside), placed in world by `pose`.
    ///
    /// Validates the mesh — non-empty, finite vertices, indices in range, no degenerate
    /// (zero-area) triangle, manifold edges (at most two triangles per edge), consistent
    /// orientation (a shared edge runs in opposite directions in its two triangles) — and
    /// returns [`ConstraintError::BadMesh`] naming the vertex, triangle or edge otherwise. Open
    /// meshes (boundary edges) are allowed. Then precomputes the vertex normals and curvature
    /// tensors (module docs). The default maximum query distance is the diagonal of the mesh's
    /// bounding box.
    pub fn new(vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>, pose: Se3) -> Result<Mesh> {
        Self::new_with_normals(vertices, triangles, pose, VertexNormals::QuadricFit)
    }

    /// [`Mesh::new`] with a choice of vertex-normal estimator (see [`VertexNormals`];
    /// [`VertexNormals::QuadricFit`] is the one to use on irregular meshes).
    pub fn new_with_normals(
        vertices: Vec<Vector3<f64>>,
        triangles: Vec<[u32; 3]>,
        pose: Se3,
        estimator: VertexNormals,
    ) -> Result<Mesh> {
        check_pose(&pose)?;
        if vertices.is_empty() {
            return Err(bad("no vertices".into()));
        }
        if triangles.is_empty() {
            return Err(bad("no triangles".into()));
        }
        let nv = vertices.len();

        // finite vertices
        for (i, x) in vertices.iter().enumerate() {
            if !x.iter().all(|c| c.is_finite()) {
                return Err(bad(format!("vertex {i} is not finite ({}, {}, {})", x.x, x.y, x.z)));
            }
        }

        // indices in range, distinct, non-degenerate triangles
        for (t, tri) in triangles.iter().enumerate() {
            for &i in tri {
                if i as usize >= nv {
                    return Err(bad(format!(
                        "triangle {t} {tri:?} refers to vertex {i}, but there are {nv} vertices"
                    )));
                }
            }
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                return Err(bad(format!("triangle {t} {tri:?} repeats a vertex (degenerate)")));
            }
            let [x0, x1, x2] = corners(&vertices, tri);
            let (e1, e2, e3) = (x1 - x0, x2 - x0, x2 - x1);
            let l2 = e1.norm_squared().max(e2.norm_squared()).max(e3.norm_squared());
            let cross = e1.cross(&e2).norm();
            if cross.is_nan() || cross <= DEGENERATE_TOL * l2 {
                return Err(bad(format!(
                    "triangle {t} {tri:?} is degenerate (zero area: |e1 × e2| = {cross:e} m²)"
                )));
            }
        }

        // manifold edges with consistent orientation
        let mut edges: HashMap<(u32, u32), EdgeUse> = HashMap::with_capacity(3 * triangles.len() / 2 + 3);
        for (t, tri) in triangles.iter().enumerate() {
            let t = t as u32;
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                let forward = a < b;
                match edges.get_mut(&key) {
                    None => {
                        let _ = edges.insert(key, EdgeUse { first: t, second: None, forward });
                    }
                    Some(e) => {
                        if let Some(second) = e.second {
                            return Err(bad(format!(
                                "edge ({}, {}) is shared by more than two triangles ({}, {second}, {t}): \
                                 non-manifold",
                                key.0, key.1, e.first
                            )));
                        }
                        if e.forward == forward {
                            return Err(bad(format!(
                                "triangles {} and {t} traverse edge ({a}, {b}) in the same direction: \
                                 inconsistent orientation (flip one of them)",
                                e.first
                            )));
                        }
                        e.second = Some(t);
                    }
                }
            }
        }

        // boundary vertices: endpoints of edges used once
        let mut boundary = vec![false; nv];
        for (&(a, b), e) in &edges {
            if e.second.is_none() {
                boundary[a as usize] = true;
                boundary[b as usize] = true;
            }
        }

        // area-weighted vertex normals: n_v ∝ Σ (x1 − x0) × (x2 − x0)
        let mut used = vec![false; nv];
        let mut normals = vec![Vector3::zeros(); nv];
        for tri in &triangles {
            let [x0, x1, x2] = corners(&vertices, tri);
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

        // quadric fit on the 2-ring: boundary vertices (the one-sided average is biased), or
        // every vertex
        let neighbours = neighbour_lists(nv, &triangles);
        let mut ring: Vec<u32> = Vec::new();
        let mut fitted = normals.clone();
        for i in 0..nv {
            let fit = match estimator {
                VertexNormals::AreaWeighted => boundary[i],
                VertexNormals::QuadricFit => true,
            };
            if !(fit && used[i]) {
                continue;
            }
            two_ring(i, &neighbours, &mut ring);
            if let Some(n) = fit_normal(&vertices[i], &normals[i], &ring, &vertices) {
                fitted[i] = n;
            }
        }
        let normals = fitted;

        // curvature tensors (Rusinkiewicz 2004), accumulated with corner Voronoi areas
        let mut shape = vec![Matrix3::zeros(); nv];
        let mut area = vec![0.0; nv];
        for (t, tri) in triangles.iter().enumerate() {
            let s_f = face_shape_operator(&vertices, &normals, tri)
                .ok_or_else(|| bad(format!("triangle {t} {tri:?}: singular curvature fit")))?;
            let [x0, x1, x2] = corners(&vertices, tri);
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

        // parry mesh for closest points
        let pverts = vertices.iter().map(geom::to_parry).collect();
        let trimesh = TriMesh::with_flags(pverts, triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(|e| bad(format!("parry rejected the mesh: {e}")))?;

        // default reach: the bounding-box diagonal
        let aabb = trimesh.local_aabb();
        let max_distance = geom::from_parry(aabb.maxs - aabb.mins).norm();

        Ok(Mesh { trimesh, pose, vertices, triangles, normals, shape, boundary, max_distance })
    }

    /// Triangulate the part of the lateral surface of a cylinder of radius `radius` \[m\],
    /// axis the local +Y (parry's and [`crate::Cylinder`]'s convention), over
    /// `|y| ≤ half_height` \[m\] and β ∈ `angle_range` \[rad\], with normals pointing outward.
    ///
    /// β is [`crate::Cylinder`]'s angle: the vertex at (β, y) is (r cos β, y, −r sin β). The
    /// grid has `n_around` × `n_along` quads, each split into two triangles along one diagonal.
    /// A range spanning exactly 2π closes the seam (a tube open at both ends). Fails with
    /// [`ConstraintError::InvalidGeometry`] for a non-positive size, an empty or reversed range,
    /// a range above 2π or zero segments.
    pub fn cylinder_patch(
        radius: f64,
        half_height: f64,
        angle_range: (f64, f64),
        n_around: usize,
        n_along: usize,
        pose: Se3,
    ) -> Result<Mesh> {
        let (b0, b1) = angle_range;
        let span = b1 - b0;
        let tau = std::f64::consts::TAU;
        let invalid = |what: String| ConstraintError::InvalidGeometry { surface: KIND, what };
        if !(radius.is_finite() && radius > 0.0 && half_height.is_finite() && half_height > 0.0) {
            return Err(invalid(format!(
                "cylinder patch radius {radius} and half height {half_height} must be positive"
            )));
        }
        if !(b0.is_finite() && b1.is_finite() && span > 0.0 && span <= tau + 1e-9) {
            return Err(invalid(format!("cylinder patch angle range ({b0}, {b1}) must be increasing, ≤ 2π")));
        }
        let closed = (span - tau).abs() <= 1e-9;
        if n_along == 0 || n_around == 0 || (closed && n_around < 3) {
            return Err(invalid(format!(
                "cylinder patch needs n_around ≥ 1 (3 for a closed tube) and n_along ≥ 1, got {n_around}, {n_along}"
            )));
        }
        let cols = if closed { n_around } else { n_around + 1 };
        let rows = n_along + 1;
        if cols.checked_mul(rows).is_none_or(|n| n > u32::MAX as usize) {
            return Err(invalid(format!("cylinder patch too fine: {cols} × {rows} vertices")));
        }

        // vertices row by row (y), column by column (β)
        let mut vertices = Vec::with_capacity(cols * rows);
        for j in 0..rows {
            let y = -half_height + 2.0 * half_height * j as f64 / n_along as f64;
            for i in 0..cols {
                let beta = b0 + span * i as f64 / n_around as f64;
                vertices.push(Vector3::new(radius * beta.cos(), y, -radius * beta.sin()));
            }
        }

        // two counter-clockwise triangles per quad: ∂β × ∂y points outward
        Mesh::new(vertices, grid_triangles(cols, n_around, n_along), pose)
    }

    /// Triangulate the height field z = `height(x, y)` \[m\] over the rectangle `x_range` ×
    /// `y_range` \[m\] of the mesh frame on a uniform grid of `nx` × `ny` quads, each split into
    /// two triangles along one diagonal, counter-clockwise seen from above (outward = local +Z
    /// side): the coordinates (u, v) of the [`Surface`] are then the grid's (x, y).
    ///
    /// Fails with [`ConstraintError::InvalidGeometry`] for an empty or reversed range, zero
    /// segments or a grid above 2³² vertices, and with [`ConstraintError::BadMesh`] for a
    /// height that is not finite; then as [`Mesh::new`].
    pub fn height_field(
        height: impl Fn(f64, f64) -> f64,
        x_range: (f64, f64),
        y_range: (f64, f64),
        nx: usize,
        ny: usize,
        pose: Se3,
    ) -> Result<Mesh> {
        let invalid = |what: String| ConstraintError::InvalidGeometry { surface: KIND, what };
        for (name, (a, b)) in [("x", x_range), ("y", y_range)] {
            if !(a.is_finite() && b.is_finite() && b > a) {
                return Err(invalid(format!("height field {name} range ({a}, {b}) must be increasing")));
            }
        }
        let (cols, rows) = (nx.saturating_add(1), ny.saturating_add(1));
        if nx == 0 || ny == 0 || cols.checked_mul(rows).is_none_or(|n| n > u32::MAX as usize) {
            return Err(invalid(format!(
                "height field needs 1 ≤ nx, ny and < 2³² vertices, got {nx} × {ny}"
            )));
        }
        let mut vertices = Vec::with_capacity(cols * rows);
        for j in 0..rows {
            let y = y_range.0 + (y_range.1 - y_range.0) * j as f64 / ny as f64;
            for i in 0..cols {
                let x = x_range.0 + (x_range.1 - x_range.0) * i as f64 / nx as f64;
                let z = height(x, y);
                if !z.is_finite() {
                    return Err(bad(format!("height field: z({x}, {y}) = {z} is not finite")));
                }
                vertices.push(Vector3::new(x, y, z));
            }
        }
        // (i, j) → (i+1, j) → (i+1, j+1) runs counter-clockwise seen from +z
        Mesh::new(vertices, grid_triangles(cols, nx, ny), pose)
    }

    /// Reject query points farther than `d` \[m\] from the mesh (Euclidean distance to the
    /// closest point) with [`ConstraintError::TooFar`]. Default: the bounding-box diagonal.
    pub fn with_max_distance(mut self, d: f64) -> Self {
        self.max_distance = d;
        self
    }

    /// The maximum query distance \[m\].
    pub fn max_distance(&self) -> f64 {
        self.max_distance
    }

    /// The same mesh placed in world by `pose` (the normals and curvatures are kept: they are
    /// in the mesh frame). Fails with [`ConstraintError::InvalidGeometry`] or
    /// [`ConstraintError::NonFinite`] for a pose that is not a finite proper rigid motion.
    pub fn with_pose(mut self, pose: Se3) -> Result<Mesh> {
        check_pose(&pose)?;
        self.pose = pose;
        Ok(self)
    }

    /// Placement of the mesh frame in world.
    pub fn pose(&self) -> &Se3 {
        &self.pose
    }

    /// Vertices in the mesh frame \[m\].
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// Triangles (vertex indices, counter-clockwise seen from outside).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// Unit vertex normals in the mesh frame (zero for vertices no triangle uses).
    pub fn vertex_normals(&self) -> &[Vector3<f64>] {
        &self.normals
    }

    /// Vertex shape operators S_v in the mesh frame \[1/m\]: symmetric, S_v n_v = 0, positive
    /// for convex outward curvature (cylinder: e_β e_βᵀ / r).
    pub fn vertex_shape_operators(&self) -> &[Matrix3<f64>] {
        &self.shape
    }

    /// Whether each vertex lies on an open boundary edge (an edge of a single triangle).
    pub fn boundary_vertices(&self) -> &[bool] {
        &self.boundary
    }
}

/// A `BadMesh` error.
/// The triangles of an `nu` × `nv` grid of quads over vertices stored row by row, `cols` per
/// row: each quad (i, j) → (i+1, j) → (i+1, j+1) → (i, j+1) split into two triangles of that
/// orientation. Column `cols` wraps to 0 (a closed tube has `cols = nu`; an open grid
/// `cols = nu + 1`, where the wrap never applies).
fn grid_triangles(cols: usize, nu: usize, nv: usize) -> Vec<[u32; 3]> {
    let idx = |i: usize, j: usize| (j * cols + i % cols) as u32;
    let mut triangles = Vec::with_capacity(2 * nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    triangles
}

fn bad(what: String) -> ConstraintError {
    ConstraintError::BadMesh { what }
}

/// Finite translation, finite proper rotation.
fn check_pose(pose: &Se3) -> Result<()> {
    finite3("mesh pose translation", &pose.translation)?;
    let r = &pose.rotation;
    if let Some((index, &value)) = r.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ConstraintError::NonFinite { what: "mesh pose rotation", index, value });
    }
    let orth = (r.transpose() * r - Matrix3::identity()).abs().max();
    if orth > 1e-9 || r.determinant() < 0.0 {
        return Err(ConstraintError::InvalidGeometry {
            surface: KIND,
            what: format!("pose rotation is not a proper rotation (|RᵀR − I| = {orth:e})"),
        });
    }
    Ok(())
}

/// The three corners of a triangle.
fn corners(vertices: &[Vector3<f64>], tri: &[u32; 3]) -> [Vector3<f64>; 3] {
    [vertices[tri[0] as usize], vertices[tri[1] as usize], vertices[tri[2] as usize]]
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

/// The vertices within two edges of `i`, without `i`.
fn two_ring(i: usize, nb: &[Vec<u32>], ring: &mut Vec<u32>) {
    ring.clear();
    for &j in &nb[i] {
        ring.push(j);
        ring.extend_from_slice(&nb[j as usize]);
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

/// Barycentric coordinates of `c` in the triangle (x0, x1, x2) (fallback when parry gives
/// none).
fn barycentric(c: &Vector3<f64>, x: &[Vector3<f64>; 3]) -> [f64; 3] {
    let (e1, e2, d) = (x[1] - x[0], x[2] - x[0], c - x[0]);
    let (d11, d12, d22) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let (d1, d2) = (d.dot(&e1), d.dot(&e2));
    let det = d11 * d22 - d12 * d12;
    let v = (d22 * d1 - d12 * d2) / det;
    let w = (d11 * d2 - d12 * d1) / det;
    [1.0 - v - w, v, w]
}

// ---------------------------------------------------------------------------------------------
// query
// ---------------------------------------------------------------------------------------------

impl Surface for Mesh {
    /// Closest point, smooth normal, φ = nᵀ(p − c), ∇²φ = S (I + φS)⁻¹, frame, chart and
    /// derivatives (module docs). Errors: [`ConstraintError::NonFinite`] for p,
    /// [`ConstraintError::TooFar`] beyond [`Mesh::max_distance`] or at/behind a focal point,
    /// [`ConstraintError::NormalUndefined`] if the interpolated normals cancel.
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
        finite3("p", p)?;
        let rot = &self.pose.rotation;

        // closest point on the faceted mesh, in the mesh frame
        let pl = rot.transpose() * (p - self.pose.translation);
        let (proj, (tri, loc)) =
            self.trimesh.project_local_point_and_get_location(geom::to_parry(&pl), false);
        let c = geom::from_parry(proj.point);
        let d = pl - c;
        let dist = d.norm();
        if dist > self.max_distance {
            return Err(ConstraintError::TooFar { surface: KIND, distance: dist, max: self.max_distance });
        }
        let Some(idx) = self.triangles.get(tri as usize) else {
            return Err(ConstraintError::NormalUndefined {
                surface: KIND,
                feature: "closest triangle",
                distance: dist,
            });
        };
        let [i0, i1, i2] = idx.map(|i| i as usize);
        let b =
            loc.barycentric_coordinates().unwrap_or_else(|| barycentric(&c, &corners(&self.vertices, idx)));

        // smooth normal: interpolated vertex normals
        let ni = self.normals[i0] * b[0] + self.normals[i1] * b[1] + self.normals[i2] * b[2];
        let len = ni.norm();
        if len.is_nan() || len <= 1e-12 {
            return Err(ConstraintError::NormalUndefined {
                surface: KIND,
                feature: "interpolated vertex normals",
                distance: dist,
            });
        }
        let n = ni / len;

        // signed distance along the smooth normal
        let phi = n.dot(&d);

        // tangent frame: t_u from local +X (local +Y near ±X), t_v = n × t_u
        let e = if n.x.abs() > FRAME_SWITCH { Vector3::y() } else { Vector3::x() };
        let ne = n.dot(&e);
        let m = e - n * ne;
        let s = m.norm();
        let tu = m / s;
        let tv = n.cross(&tu);

        // interpolated shape operator on the tangent plane (2 × 2 in (t_u, t_v))
        let sv = self.shape[i0] * b[0] + self.shape[i1] * b[1] + self.shape[i2] * b[2];
        let s11 = tu.dot(&(sv * tu));
        let s22 = tv.dot(&(sv * tv));
        let s12 = 0.5 * (tu.dot(&(sv * tv)) + tv.dot(&(sv * tu)));

        // principal curvatures; 1 + φκ > 0 short of the focal points
        let mean = 0.5 * (s11 + s22);
        let rad = (0.5 * (s11 - s22)).hypot(s12);
        for k in [mean + rad, mean - rad] {
            let focal = 1.0 + phi * k;
            if focal.is_nan() || focal <= FOCAL_MARGIN {
                return Err(ConstraintError::TooFar {
                    surface: KIND,
                    distance: phi.abs(),
                    max: 1.0 / k.abs(),
                });
            }
        }

        // ∇²φ = S (I + φS)⁻¹ on the tangent plane
        let s2 = Matrix2::new(s11, s12, s12, s22);
        let a = Matrix2::new(1.0 + phi * s11, phi * s12, phi * s12, 1.0 + phi * s22);
        let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
        let a_inv = Matrix2::new(a[(1, 1)], -a[(0, 1)], -a[(1, 0)], a[(0, 0)]) / det;
        let h2 = s2 * a_inv;
        let h2 = (h2 + h2.transpose()) * 0.5;
        let t = Matrix3x2::from_columns(&[tu, tv]);
        let h = t * h2 * t.transpose();

        // ∂c/∂p = I − nnᵀ − φ∇²φ; (u, v) = local (x, y) of c are its rows 0, 1
        let jc = Matrix3::identity() - n * n.transpose() - h * phi;
        let duv_dp = Matrix2x3::from_rows(&[jc.row(0), jc.row(1)]);

        // ∂²c_k/∂p² = −(n_k G + g_k nᵀ + n g_kᵀ), G = ∇²φ − φ(∇²φ)² (parallel shape operator)
        let g = h - h * h * phi;
        let d2 = |k: usize| {
            let gk = g.column(k).into_owned();
            -(g * n[k] + gk * n.transpose() + n * gk.transpose())
        };

        // frame rate: ω = ([n]× − (nᵀe/|Pe|) n t_vᵀ) ∇²φ ṗ
        let w = (n.cross_matrix() - n * tv.transpose() * (ne / s)) * h;

        *out = SurfacePoint {
            phi,
            closest: c,
            normal: n,
            hessian: h,
            tangent_u: tu,
            tangent_v: tv,
            uv: Vector2::new(c.x, c.y),
            duv_dp,
            d2uv_dp2: [d2(0), d2(1)],
            frame_rate: w,
        };
        to_world(out, rot, &self.pose.translation);
        Ok(())
    }

    fn coordinate_scale(&self) -> [f64; 2] {
        [1.0, 1.0]
    }

    fn kind(&self) -> &'static str {
        KIND
    }

    /// The inverse of the projection chart: the first hit of a ray cast along the mesh frame's
    /// −z from above the mesh at local (x, y) = (u, v) (parry `cast_local_ray`);
    /// [`ConstraintError::OutsideSurface`] where the ray misses the mesh.
    fn point_at(&self, uv: &nalgebra::Vector2<f64>) -> Result<Vector3<f64>> {
        use parry3d_f64::query::{Ray, RayCast};
        let top = self.vertices.iter().map(|v| v.z).fold(f64::NEG_INFINITY, f64::max) + 1.0;
        let ray = Ray::new(geom::to_parry(&Vector3::new(uv.x, uv.y, top)), geom::to_parry(&-Vector3::z()));
        match self.trimesh.cast_local_ray(&ray, f64::INFINITY, false) {
            Some(toi) => Ok(self.pose.transform_point(&Vector3::new(uv.x, uv.y, top - toi))),
            None => Err(ConstraintError::OutsideSurface {
                surface: KIND,
                what: format!("no mesh below (u, v) = ({:.4}, {:.4}) m", uv.x, uv.y),
            }),
        }
    }
}
