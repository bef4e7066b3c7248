//! Building a [`Mesh`] from vertices and triangles: validation (finite vertices, indices in
//! range, no degenerate triangle, manifold and consistently oriented edges), the boundary, the
//! estimators of [`super::estimate`] and parry's BVH for the closest-point queries.

use std::collections::HashMap;

use nalgebra::Vector3;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};
use rbd::Se3;

use super::estimate::{area_weighted_normals, fitted_normals, shape_operators};
use super::{MAX_COORDINATE, Mesh, VertexNormals, bad, check_pose, corners};
#[cfg(doc)]
use crate::error::ConstraintError;
use crate::error::Result;
use crate::geom;

/// A triangle is degenerate when |e₁ × e₂| ≤ this × (longest edge)².
const DEGENERATE_TOL: f64 = 1e-12;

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
    /// Validates the mesh — non-empty, finite vertices within [`MAX_COORDINATE`], indices in range, no degenerate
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
            if let Some(c) = x.iter().find(|c| c.abs() > MAX_COORDINATE) {
                return Err(bad(format!(
                    "vertex {i} has a coordinate of {} m: beyond the bound |x| <= 1e6 m",
                    rbd::Num(*c)
                )));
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

        // vertex normals and curvature tensors (module docs)
        let (normals, used) = area_weighted_normals(&vertices, &triangles)?;
        let normals = fitted_normals(&vertices, &triangles, &normals, &used, &boundary, estimator);
        let shape = shape_operators(&vertices, &triangles, &normals, &used)?;

        // parry mesh for closest points
        let pverts = vertices.iter().map(geom::to_parry).collect();
        let trimesh = TriMesh::with_flags(pverts, triangles.clone(), TriMeshFlags::ORIENTED)
            .map_err(|e| bad(format!("parry rejected the mesh: {e}")))?;

        // default reach: the bounding-box diagonal
        let aabb = trimesh.local_aabb();
        let max_distance = geom::from_parry(aabb.maxs - aabb.mins).norm();

        Ok(Mesh { trimesh, pose, vertices, triangles, normals, shape, boundary, max_distance })
    }
}
