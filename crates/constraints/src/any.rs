//! [`AnySurface`]: one of this crate's surfaces (the analytic ones by value, a mesh shared by
//! `Arc`), for holders that must both query a surface and read its parameters back (a
//! scenario, the Python bindings).

use std::sync::Arc;

use nalgebra::{Vector2, Vector3};
use rbd::Se3;

use crate::error::Result;
use crate::surface::{Surface, SurfacePoint};
use crate::{Cylinder, Mesh, Plane, Sphere};

/// A plane, cylinder, sphere or mesh. It is a [`Surface`] itself (each call forwards to the
/// variant), and keeps the concrete type for its parameters.
#[derive(Clone, Debug)]
pub enum AnySurface {
    /// A plane.
    Plane(Plane),
    /// A cylinder.
    Cylinder(Cylinder),
    /// A sphere.
    Sphere(Sphere),
    /// A triangle mesh, shared (every controller and simulator of a scenario queries the same
    /// one; cloning the surface does not copy it).
    Mesh(Arc<Mesh>),
}

impl AnySurface {
    /// The variant as a trait object.
    pub fn as_surface(&self) -> &dyn Surface {
        match self {
            AnySurface::Plane(s) => s,
            AnySurface::Cylinder(s) => s,
            AnySurface::Sphere(s) => s,
            AnySurface::Mesh(s) => s.as_ref(),
        }
    }

    /// Placement of the surface frame in world.
    pub fn pose(&self) -> &Se3 {
        match self {
            AnySurface::Plane(s) => s.pose(),
            AnySurface::Cylinder(s) => s.pose(),
            AnySurface::Sphere(s) => s.pose(),
            AnySurface::Mesh(s) => s.pose(),
        }
    }
}

impl Surface for AnySurface {
    fn query(&self, p: &Vector3<f64>, out: &mut SurfacePoint) -> Result<()> {
        self.as_surface().query(p, out)
    }
    fn coordinate_scale(&self) -> [f64; 2] {
        self.as_surface().coordinate_scale()
    }
    fn kind(&self) -> &'static str {
        self.as_surface().kind()
    }
    fn point_at(&self, uv: &Vector2<f64>) -> Result<Vector3<f64>> {
        self.as_surface().point_at(uv)
    }
}
