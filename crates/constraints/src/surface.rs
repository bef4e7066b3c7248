//! The [`Surface`] abstraction: what the contact constraint needs to know about a surface at a
//! point p of space (not only on the surface).
//!
//! Conventions (ARCHITECTURE.md): signed distance φ(p) > 0 outside, outward unit normal n = ∇φ,
//! Hessian ∇²φ (the shape operator, extended off the surface). All outputs are in world axes.

use nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};

use crate::error::Result;

/// Everything a surface says about one query point p, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Signed distance φ(p) \[m\], positive outside.
    pub phi: f64,
    /// Closest point on the surface.
    pub closest: Vector3<f64>,
    /// Outward unit normal n = ∇φ(p).
    pub normal: Vector3<f64>,
    /// Hessian ∇²φ(p) \[1/m\] (zero for a plane, (I − aaᵀ − nnᵀ)/ρ for a cylinder).
    pub hessian: Matrix3<f64>,
    /// Unit tangent along increasing u (first surface coordinate).
    pub tangent_u: Vector3<f64>,
    /// Unit tangent along increasing v; (tangent_u, tangent_v, normal) is right-handed.
    pub tangent_v: Vector3<f64>,
    /// Surface coordinates (u, v) of p, in the surface's natural units (plane: m, m;
    /// cylinder: β rad, axial m; sphere: azimuth rad, elevation rad).
    pub uv: Vector2<f64>,
    /// ∂(u, v)/∂p (2 × 3).
    pub duv_dp: Matrix2x3<f64>,
    /// Hessians ∂²u/∂p² and ∂²v/∂p², so that d/dt(∂uv/∂p ṗ) = ∂uv/∂p p̈ + (ṗᵀ H_u ṗ, ṗᵀ H_v ṗ).
    pub d2uv_dp2: [Matrix3<f64>; 2],
    /// W with ω = W ṗ: the angular velocity of the frame (tangent_u, tangent_v, normal) when p
    /// moves with velocity ṗ.
    pub frame_rate: Matrix3<f64>,
}

impl Default for SurfacePoint {
    fn default() -> Self {
        Self {
            phi: 0.0,
            closest: Vector3::zeros(),
            normal: Vector3::z(),
            hessian: Matrix3::zeros(),
            tangent_u: Vector3::x(),
            tangent_v: Vector3::y(),
            uv: Vector2::zeros(),
            duv_dp: Matrix2x3::zeros(),
            d2uv_dp2: [Matrix3::zeros(); 2],
            frame_rate: Matrix3::zeros(),
        }
    }
}

/// A surface the tool can be pressed on. Implementations: [`crate::Plane`], [`crate::Cylinder`],
/// [`crate::Sphere`], [`crate::Mesh`].
///
/// `query` must not allocate: it runs in the 1 kHz loop.
pub trait Surface: std::fmt::Debug + Send + Sync {
    /// Evaluate φ, n, ∇²φ, the tangent frame and the coordinates at the world point `p`.
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()>;

    /// Factors that turn (u, v) into lengths \[m per unit\] (plane (1, 1), cylinder (r, 1),
    /// sphere (r, r)): the free coordinates of a contact are `diag(scale) (u, v)`, so that
    /// stiffnesses are in N/m on every surface.
    fn coordinate_scale(&self) -> [f64; 2];

    /// A short name for messages ("plane", "cylinder", …).
    fn kind(&self) -> &'static str;

    /// The world point on the surface at natural coordinates `uv` (the inverse of the chart),
    /// used to place desired positions. Surfaces without an explicit inverse return
    /// [`crate::ConstraintError::Unsupported`].
    fn point_at(&self, uv: &nalgebra::Vector2<f64>) -> Result<Vector3<f64>> {
        let _ = uv;
        Err(crate::ConstraintError::Unsupported { surface: self.kind(), what: "point_at (inverse chart)" })
    }
}

/// Express a local-frame [`SurfacePoint`] in world axes: `r` rotates local to world, `t` is the
/// local origin in world.
pub(crate) fn to_world(sp: &mut SurfacePoint, r: &Matrix3<f64>, t: &Vector3<f64>) {
    let rt = r.transpose();
    sp.closest = r * sp.closest + t;
    sp.normal = r * sp.normal;
    sp.hessian = r * sp.hessian * rt;
    sp.tangent_u = r * sp.tangent_u;
    sp.tangent_v = r * sp.tangent_v;
    sp.duv_dp *= rt;
    for h in &mut sp.d2uv_dp2 {
        *h = r * *h * rt;
    }
    sp.frame_rate = r * sp.frame_rate * rt;
}
