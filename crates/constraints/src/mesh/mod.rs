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
//!   A neighbour of valence above 64 (the centre of a fan, as CAD exporters write caps) adds
//!   itself but not its own neighbours to a 2-ring: the fits stay linear in the triangles
//!   (the full 2-rings of a fan's rim cost O(k²): 80,000 fan triangles took 471 s).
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

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};
use parry3d_f64::query::PointQueryWithLocation;
use parry3d_f64::shape::TriMesh;
use rbd::Se3;

use crate::error::{ConstraintError, Result, finite3};
use crate::geom;
use crate::surface::{Surface, SurfacePoint, to_world};

mod build;
mod estimate;
pub mod file;
mod generate;

/// Surface kind for messages.
const KIND: &str = "mesh";

/// The largest vertex coordinate of a mesh \[m, mesh frame\]: `|x| <=` this, as rbd's
/// [`rbd::limits::MAX_LENGTH`] for lengths of a model. Beyond it areas and curvatures
/// overflow (a 1e154 m triangle has an infinite area); [`Mesh::new`] and the file reader refuse
/// such vertices by name.
pub const MAX_COORDINATE: f64 = rbd::limits::MAX_LENGTH;

/// Above this |n · X| the tangent t_u is built from local +Y instead of +X.
const FRAME_SWITCH: f64 = 0.99;

/// Focal-point margin: 1 + φκ must stay above this.
const FOCAL_MARGIN: f64 = 1e-6;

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

impl Mesh {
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
