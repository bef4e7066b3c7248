//! Triangle meshes from files: Wavefront OBJ (`tobj`, read in f64) and STL, binary or ASCII
//! (`stl_io`, single precision by the format), into a [`Mesh`] with its smooth normals and
//! curvature estimate.
//!
//! ```no_run
//! use constraints::mesh::file::MeshFileOptions;
//! use constraints::rbd::Se3;
//! use constraints::{Mesh, Surface};
//!
//! # fn main() -> Result<(), constraints::ConstraintError> {
//! // a part modelled in millimetres, its mesh frame placed 0.5 m in front of the robot
//! let options = MeshFileOptions { scale: 1e-3, ..Default::default() };
//! let pose = Se3::from_xyz_rpy([0.5, 0.0, 0.1], [0.0; 3]);
//! let part = Mesh::from_file_with("models/part.stl", pose, &options)?;
//! println!("{} triangles, surface kind {}", part.triangles().len(), part.kind());
//! # Ok(()) }
//! ```
//!
//! # What is read
//! - **OBJ**: the `v` positions and the `f` faces of every object and group, merged into one
//!   mesh; polygons are split into fans (v₀ vᵢ vᵢ₊₁). Normals, texture coordinates, points,
//!   lines and materials are ignored (a `mtllib` is not opened): the normals and curvatures are
//!   estimated from the geometry ([`Mesh::new`]).
//! - **STL**: every facet's three vertices (its stored normal is ignored). Binary files are
//!   recognised by their size (84 + 50 n bytes for n facets) even when their header starts
//!   with `solid`; ASCII files start with `solid`.
//!
//! The extension picks the format (`.obj`, `.stl`, any case).
//!
//! # Welding
//! STL has no shared vertices (each facet stores its own three), and OBJ exporters often
//! split vertices at seams. Without shared vertices every triangle would be its own patch with
//! a boundary all around, so the normals would not be smooth and the curvature estimate would
//! be meaningless. Vertices within [`MeshFileOptions::weld_tolerance`] of a first vertex (after
//! scaling, Euclidean) are therefore merged into it, in file order ([`weld`]); with a
//! tolerance of 0 only exactly equal positions are merged. A triangle that loses a corner by
//! welding (two corners within the tolerance) is an error, not silently dropped.
//!
//! # Conventions of the file
//! Lengths in the file's unit times [`MeshFileOptions::scale`] are metres. Triangles are
//! counter-clockwise seen from the outside (the side the tool presses on), as for
//! [`Mesh::new`]; the mesh frame's local +X gives the tangent t_u and the coordinates are the
//! local (x, y) (see the [`crate::mesh`] docs), so a part is best modelled as a height field
//! seen along its local +Z.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use nalgebra::Vector3;
use rbd::{Num, Se3};

use super::{MAX_COORDINATE, Mesh};
use crate::error::{ConstraintError, Result};

/// How a mesh file is read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshFileOptions {
    /// Factor from the file's length unit to metres (1 for a file in m, 1e-3 for mm); applied
    /// to every vertex before welding. Default 1.
    pub scale: f64,
    /// Vertices closer than this \[m, after scaling\] are welded into one (see the module docs);
    /// 0 welds only exactly equal positions. Default 1e-6 m: above the rounding of single
    /// precision STL coordinates of a part within a few metres of its origin, far below any
    /// edge of a mesh fine enough for curvature estimates.
    pub weld_tolerance: f64,
}

impl Default for MeshFileOptions {
    fn default() -> Self {
        Self { scale: 1.0, weld_tolerance: DEFAULT_WELD_TOLERANCE }
    }
}

/// The default [`MeshFileOptions::weld_tolerance`] \[m\].
pub const DEFAULT_WELD_TOLERANCE: f64 = 1e-6;

/// Welded vertices \[m\] and triangles (vertex indices, counter-clockwise seen from outside),
/// as [`Mesh::new`] takes them.
pub type MeshData = (Vec<Vector3<f64>>, Vec<[u32; 3]>);

/// Points as read and the three point indices of every triangle (before welding).
type Soup = (Vec<Vector3<f64>>, Vec<[usize; 3]>);

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// STL, binary or ASCII.
    Stl,
}

impl MeshFormat {
    /// The format of a file name's extension (`.obj`, `.stl`, any case), if known.
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "obj" => Some(MeshFormat::Obj),
            "stl" => Some(MeshFormat::Stl),
            _ => None,
        }
    }
}

impl Mesh {
    /// Read a triangle mesh from an OBJ or STL file (format by extension), weld its
    /// duplicate vertices and build the [`Mesh`] placed in world by `pose`, with the default
    /// [`MeshFileOptions`] (file in metres, weld tolerance 1 µm). See [`crate::mesh::file`].
    ///
    /// Errors: [`ConstraintError::MeshFileRead`] (the file cannot be read),
    /// [`ConstraintError::MeshFileRefused`] (a device, FIFO or folder, or a file over 256 MiB:
    /// refused before reading), [`ConstraintError::MeshFileFormat`] (unknown extension, not
    /// OBJ/STL, no triangles, a vertex that is not finite or has a coordinate beyond
    /// [`MAX_COORDINATE`] after scaling), [`ConstraintError::MeshFileGeometry`] (a degenerate,
    /// collapsed or repeated triangle, a non-manifold edge, inconsistent orientation), each
    /// naming the file; [`ConstraintError::InvalidGeometry`] for an improper pose.
    pub fn from_file(path: impl AsRef<Path>, pose: Se3) -> Result<Mesh> {
        Self::from_file_with(path, pose, &MeshFileOptions::default())
    }

    /// [`Mesh::from_file`] with a unit scale and weld tolerance.
    pub fn from_file_with(path: impl AsRef<Path>, pose: Se3, options: &MeshFileOptions) -> Result<Mesh> {
        let path = path.as_ref();
        let (vertices, triangles) = read(path, options)?;
        Mesh::new(vertices, triangles, pose).map_err(|e| in_file(path, e))
    }
}

/// Read the welded vertices \[m\] and triangles of an OBJ or STL file (format by extension),
/// ready for [`Mesh::new`]; errors as [`Mesh::from_file`].
pub fn read(path: &Path, options: &MeshFileOptions) -> Result<MeshData> {
    let Some(format) = MeshFormat::from_path(path) else {
        let ext =
            path.extension().map_or_else(|| "none".to_string(), |e| format!("`.{}`", e.to_string_lossy()));
        return Err(format_error(
            path,
            format!("unknown mesh file extension {ext}: use a Wavefront .obj or an .stl file"),
        ));
    };
    // a regular file of at most 256 MiB: /dev/urandom or a folder is refused before reading
    let bytes = hfic_io::read_bytes(path, hfic_io::Input::Mesh)?;
    parse(&bytes, format, options, path)
}

/// [`read`] for a file's contents: `name` is the file named in messages.
pub fn parse(bytes: &[u8], format: MeshFormat, options: &MeshFileOptions, name: &Path) -> Result<MeshData> {
    let (scale, tol) = (options.scale, options.weld_tolerance);
    if !(scale.is_finite() && scale > 0.0) {
        return Err(format_error(name, format!("scale {scale} must be positive and finite")));
    }
    if !(tol.is_finite() && tol >= 0.0) {
        return Err(format_error(name, format!("weld tolerance {tol} m must be finite and ≥ 0")));
    }
    let (points, corners) = match format {
        MeshFormat::Obj => parse_obj(bytes, name)?,
        MeshFormat::Stl => parse_stl(bytes, name)?,
    };
    if corners.is_empty() {
        let hint = match format {
            MeshFormat::Obj => "no `f` faces",
            MeshFormat::Stl => "no facets",
        };
        return Err(format_error(name, format!("the file holds no triangles ({hint})")));
    }
    let mut scaled = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let x = p * scale;
        if !x.iter().all(|c| c.is_finite()) {
            return Err(format_error(name, format!("vertex {i} is not finite ({}, {}, {})", p.x, p.y, p.z)));
        }
        if let Some(c) = x.iter().find(|c| c.abs() > MAX_COORDINATE) {
            return Err(format_error(
                name,
                format!(
                    "vertex {i} has a coordinate of {} m (after scale {}): beyond the bound |x| <= 1e6 m",
                    Num(*c),
                    Num(scale)
                ),
            ));
        }
        scaled.push(x);
    }
    if scaled.len() > u32::MAX as usize {
        return Err(format_error(name, format!("{} vertices: more than 2³² − 1", scaled.len())));
    }
    let (vertices, remap) = weld(&scaled, tol);

    // triangles on the welded vertices: none collapsed, none repeated
    let mut triangles = Vec::with_capacity(corners.len());
    let mut first_of: HashMap<[u32; 3], usize> = HashMap::with_capacity(corners.len());
    for (t, c) in corners.iter().enumerate() {
        let tri = [remap[c[0]], remap[c[1]], remap[c[2]]];
        if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
            return Err(in_file(
                name,
                ConstraintError::BadMesh {
                    what: format!(
                        "triangle {t} collapses: two of its corners are within the weld tolerance \
                         {tol:e} m (a degenerate sliver; lower the weld tolerance if the part has \
                         edges that short)"
                    ),
                },
            ));
        }
        let mut key = tri;
        key.sort_unstable();
        if let Some(&s) = first_of.get(&key) {
            return Err(in_file(
                name,
                ConstraintError::BadMesh {
                    what: format!("triangle {t} repeats triangle {s} (the same three vertices)"),
                },
            ));
        }
        let _ = first_of.insert(key, t);
        triangles.push(tri);
    }
    Ok((vertices, triangles))
}

/// Merge points within `tolerance` \[m\] (Euclidean) of an earlier kept point into it, in
/// order; `tolerance = 0` merges only equal points (0.0 and −0.0 are equal). Returns the kept
/// points and, for every input point, the index of the point it became.
///
/// The grid search finds every kept point within the tolerance; a point is merged with the
/// first such point (clusters are not chained: points 0.8 tol apart in a row alternate
/// between kept and merged).
pub fn weld(points: &[Vector3<f64>], tolerance: f64) -> (Vec<Vector3<f64>>, Vec<u32>) {
    let mut kept: Vec<Vector3<f64>> = Vec::new();
    let mut remap = Vec::with_capacity(points.len());
    if tolerance > 0.0 {
        // cells of the tolerance's size: a match lies in one of the 27 cells around
        let cell = |x: f64| (x / tolerance).floor() as i64;
        let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::with_capacity(points.len());
        let tol2 = tolerance * tolerance;
        // a point equal to an earlier one becomes what that one became (the kept points within
        // the tolerance of it then are those of that time and later ones, of larger indices):
        // the six facets around an STL vertex cost one grid search, not six
        let bits = |x: f64| (x + 0.0).to_bits();
        let mut seen: HashMap<[u64; 3], u32> = HashMap::with_capacity(points.len());
        for p in points {
            let key = [bits(p.x), bits(p.y), bits(p.z)];
            if let Some(&j) = seen.get(&key) {
                remap.push(j);
                continue;
            }
            let k = [cell(p.x), cell(p.y), cell(p.z)];
            let mut found: Option<u32> = None;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let key = [k[0].saturating_add(dx), k[1].saturating_add(dy), k[2].saturating_add(dz)];
                        for &j in grid.get(&key).map_or(&[][..], Vec::as_slice) {
                            if (kept[j as usize] - p).norm_squared() <= tol2 {
                                found = Some(found.map_or(j, |f| f.min(j)));
                            }
                        }
                    }
                }
            }
            let j = found.unwrap_or_else(|| {
                let j = kept.len() as u32;
                kept.push(*p);
                grid.entry(k).or_default().push(j);
                j
            });
            seen.insert(key, j);
            remap.push(j);
        }
    } else {
        let bits = |x: f64| (x + 0.0).to_bits();
        let mut index: HashMap<[u64; 3], u32> = HashMap::with_capacity(points.len());
        for p in points {
            let j = *index.entry([bits(p.x), bits(p.y), bits(p.z)]).or_insert_with(|| {
                kept.push(*p);
                (kept.len() - 1) as u32
            });
            remap.push(j);
        }
    }
    (kept, remap)
}

/// Write `vertices` \[m\] and `triangles` (0-based, counter-clockwise seen from outside) as a
/// Wavefront OBJ text: the lines of `comment` as `#` comments, then one `v x y z` per vertex
/// (shortest text that reads back to the same f64) and one `f a b c` per triangle (1-based).
/// [`read`] of the result gives the same vertices and triangles (for a mesh without
/// duplicate vertices), the vertices numbered in the order the faces first use them.
pub fn write_obj(
    w: &mut impl Write,
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    comment: &str,
) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(w);
    for line in comment.lines() {
        writeln!(w, "# {line}")?;
    }
    for v in vertices {
        writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
    }
    for t in triangles {
        writeln!(w, "f {} {} {}", u64::from(t[0]) + 1, u64::from(t[1]) + 1, u64::from(t[2]) + 1)?;
    }
    w.flush()
}

/// Positions and triangle corners (indices into the positions) of an OBJ file.
fn parse_obj(bytes: &[u8], name: &Path) -> Result<Soup> {
    // `..Default::default()` keeps this compiling when another crate enables tobj's
    // `merging` or `reordering` features (each adds a field)
    #[allow(clippy::needless_update)]
    let opts = tobj::LoadOptions {
        single_index: false,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = std::io::Cursor::new(bytes);
    // materials are not needed: no `mtllib` is opened
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
            .map_err(|e| format_error(name, format!("not a valid OBJ file: {e}")))?;
    let mut points = Vec::new();
    let mut corners = Vec::new();
    for m in &models {
        let base = points.len();
        let pos = &m.mesh.positions;
        if pos.len() % 3 != 0 || m.mesh.indices.len() % 3 != 0 {
            return Err(format_error(name, format!("object `{}`: incomplete positions or faces", m.name)));
        }
        points.extend(pos.chunks_exact(3).map(|c| Vector3::new(c[0], c[1], c[2])));
        let n = pos.len() / 3;
        for f in m.mesh.indices.chunks_exact(3) {
            let c = [f[0] as usize, f[1] as usize, f[2] as usize];
            if c.iter().any(|&i| i >= n) {
                return Err(format_error(
                    name,
                    format!("object `{}`: a face refers to a missing vertex", m.name),
                ));
            }
            corners.push([base + c[0], base + c[1], base + c[2]]);
        }
    }
    Ok((points, corners))
}

/// Positions and triangle corners of an STL file (three new points per facet).
fn parse_stl(bytes: &[u8], name: &Path) -> Result<Soup> {
    // stl_io tells ASCII from binary by a leading "solid ": binary files whose header starts
    // with "solid" (some exporters write that) are recognised by their exact size instead, and
    // an ASCII "solid" without a name gets one
    let binary_size = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        bytes.len() as u64 == 84 + 50 * n
    };
    let mut data = std::borrow::Cow::Borrowed(bytes);
    if binary_size && bytes.starts_with(b"solid") {
        data.to_mut()[..5].copy_from_slice(b"\0\0\0\0\0");
    } else if !binary_size && bytes.starts_with(b"solid") && !bytes.starts_with(b"solid ") {
        let mut v = b"solid ".to_vec();
        v.extend_from_slice(&bytes[5..]);
        data = std::borrow::Cow::Owned(v);
    }
    let bad = |e: std::io::Error| format_error(name, format!("not a valid STL file: {e}"));
    let mut cursor = std::io::Cursor::new(data.as_ref());
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(bad)?;
    let mut points = Vec::new();
    let mut corners = Vec::new();
    for t in reader {
        let t = t.map_err(bad)?;
        let base = points.len();
        for v in &t.vertices {
            points.push(Vector3::new(f64::from(v.0[0]), f64::from(v.0[1]), f64::from(v.0[2])));
        }
        corners.push([base, base + 1, base + 2]);
    }
    Ok((points, corners))
}

fn format_error(path: &Path, what: String) -> ConstraintError {
    ConstraintError::MeshFileFormat { path: path.display().to_string(), what }
}

/// A mesh error of [`Mesh::new`] as an error of the file.
fn in_file(path: &Path, e: ConstraintError) -> ConstraintError {
    match e {
        e @ ConstraintError::BadMesh { .. } => {
            ConstraintError::MeshFileGeometry { path: path.display().to_string(), source: Box::new(e) }
        }
        e => e,
    }
}
