//! The one place where ldpm talks to parry3d-f64 (glam types since parry 0.26); everything else
//! stays in nalgebra. Conversions go through nalgebra's `convert-glam033`.

use crate::error::{Error, Result};
use crate::math::Vec3;
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::{PointQuery, Ray};
use parry3d_f64::shape::{CompositeShapeRef, TriMesh, TriMeshFlags};

/// A closed, outward-oriented triangle mesh with pseudo-normal inside tests.
pub(crate) struct ParryMesh {
    mesh: TriMesh,
}

impl std::fmt::Debug for ParryMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ParryMesh({} triangles)", self.mesh.indices().len())
    }
}

impl ParryMesh {
    pub(crate) fn new(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self> {
        let v: Vec<PVec> = vertices.iter().map(|p| PVec::from(*p)).collect();
        let mesh = TriMesh::with_flags(v, triangles.to_vec(), TriMeshFlags::ORIENTED)
            .map_err(|e| Error::Geometry(format!("parry rejected the mesh: {e}")))?;
        Ok(Self { mesh })
    }

    /// The triangle (index into the triangles given to [`ParryMesh::new`]) nearest to `p`.
    pub(crate) fn nearest_triangle(&self, p: &Vec3) -> Option<usize> {
        CompositeShapeRef(&self.mesh)
            .project_local_point_and_get_feature(PVec::from(*p), f64::MAX)
            .map(|(id, _, _)| id as usize)
    }

    /// The first triangle hit by the ray from `origin` along the unit vector `dir` within
    /// `max` (mm): `(distance, triangle)`.
    pub(crate) fn ray_hit(&self, origin: &Vec3, dir: &Vec3, max: f64) -> Option<(f64, usize)> {
        let ray = Ray::new(PVec::from(*origin), PVec::from(*dir));
        CompositeShapeRef(&self.mesh)
            .cast_local_ray_and_get_normal(&ray, max, false)
            .map(|(id, hit)| (hit.time_of_impact, id as usize))
    }

    /// Closest boundary point and whether `p` is inside.
    pub(crate) fn project(&self, p: &Vec3) -> (Vec3, bool) {
        let proj = self.mesh.project_local_point(PVec::from(*p), false);
        (Vec3::from(proj.point), proj.is_inside)
    }
}
