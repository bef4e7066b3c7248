//! Mesh generators: a triangulated cylinder patch and a height field z = h(x, y) on a uniform
//! grid, both built with [`Mesh::new`].

use nalgebra::Vector3;
use rbd::Se3;

use super::{KIND, Mesh, bad};
use crate::error::{ConstraintError, Result};
#[cfg(doc)]
use crate::surface::Surface;

impl Mesh {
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
}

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
