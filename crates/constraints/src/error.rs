//! The crate's error type: geometry that cannot give a normal, a coordinate or a distance is a
//! typed error, never a NaN.

/// Errors of surface queries and contact constraints.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConstraintError {
    /// The normal is undefined at this point (on a cylinder's axis, at a sphere's centre).
    #[error("{surface}: normal undefined at distance {distance:e} m from the {feature}")]
    NormalUndefined {
        /// Surface kind.
        surface: &'static str,
        /// The degenerate feature ("axis", "centre").
        feature: &'static str,
        /// Distance of the query point from it \[m\].
        distance: f64,
    },
    /// The surface coordinates are singular at this point (a sphere's poles).
    #[error("{surface}: surface coordinates singular at the {feature} (distance {distance:e} m)")]
    CoordinateSingular {
        /// Surface kind.
        surface: &'static str,
        /// The singular feature.
        feature: &'static str,
        /// Distance from the singular set \[m\].
        distance: f64,
    },
    /// The query point is too far from a bounded surface for its closest point to be meaningful.
    #[error("{surface}: point is {distance} m from the surface, beyond the allowed {max} m")]
    TooFar {
        /// Surface kind.
        surface: &'static str,
        /// Distance found \[m\].
        distance: f64,
        /// The surface's limit \[m\].
        max: f64,
    },
    /// The closest point lies beyond the end of a bounded surface (past a cylinder's end).
    #[error("{surface}: closest point beyond the surface's edge ({what})")]
    OutsideSurface {
        /// Surface kind.
        surface: &'static str,
        /// What was exceeded, with numbers.
        what: String,
    },
    /// A surface description that makes no sense (non-positive radius, non-unit axis, …).
    #[error("{surface}: invalid geometry: {what}")]
    InvalidGeometry {
        /// Surface kind.
        surface: &'static str,
        /// What is wrong.
        what: String,
    },
    /// A mesh that cannot carry smooth normals and curvatures.
    #[error("mesh: {what}")]
    BadMesh {
        /// What is wrong (degenerate triangle, non-manifold edge, inconsistent orientation, …).
        what: String,
    },
    /// A mesh file that could not be read (missing, unreadable).
    #[error("mesh file {path}: {source}")]
    MeshFileRead {
        /// The file, as given.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// A mesh file that was refused before reading: a device (`/dev/urandom`, `/dev/zero`),
    /// FIFO or folder, or a file larger than `hfic_io::Input::Mesh`'s limit (256 MiB); the
    /// message names the file. A missing or unreadable file is [`ConstraintError::MeshFileRead`].
    #[error(transparent)]
    MeshFileRefused(hfic_io::ReadError),
    /// A mesh file that is not a mesh this crate reads: unknown extension, not OBJ/STL syntax,
    /// no triangles, an invalid scale or weld tolerance.
    #[error("mesh file {path}: {what}")]
    MeshFileFormat {
        /// The file, as given.
        path: String,
        /// What is wrong, in the file's terms.
        what: String,
    },
    /// A mesh file whose triangles cannot carry smooth normals and curvatures (degenerate or
    /// collapsed triangles, non-manifold edges, inconsistent orientation): `source` is the
    /// [`ConstraintError::BadMesh`] of [`crate::Mesh::new`], its triangles counted from 0 in
    /// file order (polygons split into fans), its vertices after welding.
    #[error("mesh file {path}: {source}")]
    MeshFileGeometry {
        /// The file, as given.
        path: String,
        /// The mesh error.
        #[source]
        source: Box<ConstraintError>,
    },
    /// An operation this surface does not provide.
    #[error("{surface}: {what} is not available")]
    Unsupported {
        /// Surface kind.
        surface: &'static str,
        /// The operation.
        what: &'static str,
    },
    /// A NaN or infinite entry in an input.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the first bad entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A workspace built for another model or constraint.
    #[error("constraint workspace built for nv = {ws_nv}, model has nv = {nv}")]
    WorkspaceMismatch {
        /// nv of the workspace.
        ws_nv: usize,
        /// nv of the model.
        nv: usize,
    },
    /// An error of the rigid-body layer (wrong lengths, unknown frame, …).
    #[error(transparent)]
    Rbd(#[from] rbd::RbdError),
}

/// Shorthand for `Result<T, ConstraintError>`.
pub type Result<T> = std::result::Result<T, ConstraintError>;

/// A 3-vector with finite entries.
pub(crate) fn finite3(what: &'static str, v: &nalgebra::Vector3<f64>) -> Result<()> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ConstraintError::NonFinite { what, index, value });
        }
    }
    Ok(())
}

impl From<hfic_io::ReadError> for ConstraintError {
    /// A file that cannot be opened or read stays [`ConstraintError::MeshFileRead`]; every
    /// other refusal is [`ConstraintError::MeshFileRefused`].
    fn from(e: hfic_io::ReadError) -> Self {
        match e {
            hfic_io::ReadError::Io { path, source, .. } => ConstraintError::MeshFileRead { path, source },
            other => ConstraintError::MeshFileRefused(other),
        }
    }
}
