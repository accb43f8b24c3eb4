//! Specimens: the [`Domain`] trait and the built-in shapes, plus surface-node generation
//! (formulation §2.5).
//!
//! Shapes (all lengths in mm), each a variant of [`Shape`] (name, sizes and the questions the
//! rest of the crate asks a shape) with its domain type:
//!
//! | shape | [`Shape`] | type | size |
//! |---|---|---|---|
//! | `prism` | [`Shape::Prism`] | [`Prism`] | `[0,LX]×[0,LY]×[0,LZ]` |
//! | `cylinder` | [`Shape::Cylinder`] | [`Cylinder`] | diameter `D`, height `H`, axis z, centred on x = y = 0, `0 ≤ z ≤ H` |
//! | `dogbone` | [`Shape::Dogbone`] | [`Dogbone`] | `W` (x) × `T` (y) × `H` (z), neck `w` over gauge length `G` |
//! | `notched-prism` | [`Shape::NotchedPrism`] | [`NotchedPrism`] | `LX × LY × LZ`, notch of width `b` and depth `a` in face y = 0 |
//! | `mesh` | [`Shape::Mesh`] | [`MeshDomain`] | a closed, consistently oriented triangle mesh (STL or OBJ) |
//!
//! ## Surface nodes (§2.5)
//!
//! [`Domain::surface_nodes`] returns zero-size nodes lying exactly on the surface at a spacing
//! `h` (mm), built feature by feature, as the Workbench's surface mesh does:
//!
//! 1. every geometric corner gets a node;
//! 2. every sharp edge (line, circular arc or a tangent-continuous chain of them; for meshes,
//!    chains of edges whose dihedral angle exceeds 30°) gets nodes at equal arc-length spacing
//!    `L/n`, `n = max(1, round(L/h))`, so that the spacing lies in `[2h/3, 3h/2]` for edges
//!    longer than `h/2`; closed edges (circles) get at least 3 nodes;
//! 3. every face is covered by seeded dart throwing (a Poisson-disk sample): uniform random points
//!    on the face, kept when no node lies closer than `0.75·h` among the nodes of that face, of
//!    its boundary edges and of the faces sampled before that touch it (share an edge or meet it
//!    tangentially), with a fixed budget of 12 attempts per `(0.75 h)²` of face area. Faces that
//!    do not touch do not see each other, so the two walls of a notch narrower than `h` are both
//!    sampled.
//!
//! Smooth faces are never cut by edges: an arc running tangentially into a segment (the dogbone
//! neck, the round notch tip) has no edge there. Two nodes come closer than `h/2` only across
//! such a narrow gap or along edges shorter than `h/2`.
//!
//! **Thin notches** (docs/meshing.md). The walls of a notch narrower than `h` are not sampled
//! independently, because the Delaunay of two independent samples bridges the notch. On
//! extruded shapes (the notched prism) the notch's chain of profile pieces gets *matched rows*:
//! staggered rows along the sweep carrying the same profile points, so that the two walls hold
//! mirror images, at a wall spacing `h_w ≤ h` that keeps particle centres out of the walls'
//! Delaunay spheres, and a round tip sampled at quarter or half turns
//! ([`NotchedPrism::tip_deviation`]). On meshes, every dart on a face with a facing wall closer
//! than `h` (found by a ray along the outward normal) comes with its mirror image on that wall.
//! No two nodes of a thin notch come closer than `min(d0, b)/2` (with `d0 = h/1.5`).
//!
//! The default spacing is [`default_surface_spacing`]`(d0) = 1.5·d0`, the middle of the
//! Workbench's range `[d0, 2·d0]`: at `h = d0` neighbouring surface nodes (tessellation diameter
//! `1.1·d0`) would overlap, and at `2·d0` the surface would be sampled more coarsely than the
//! smallest particles behind it.

mod cylinder;
mod dogbone;
mod mesh;
mod mesh_check;
mod notched_prism;
mod parry_adapter;
mod prism;
mod profile;
mod shape;
pub(crate) mod surface;

pub use cylinder::Cylinder;
pub use dogbone::Dogbone;
pub use mesh::{write_stl_ascii, MeshDomain, MeshOptions};
pub use notched_prism::NotchedPrism;
pub use prism::Prism;
pub(crate) use shape::ShapeInput;
pub use shape::{min_notch_width, FacetingAllowance, RecoveryHints, Shape};

use crate::error::Result;
use crate::math::Vec3;
use rand::rngs::ChaCha8Rng;
use std::path::Path;

/// A specimen: a closed region of space (mm) with the queries particle placement needs.
pub trait Domain: Send + Sync {
    /// Short name of the shape (`"prism"`, `"cylinder"`, ...).
    fn name(&self) -> &str;
    /// Volume, mm³.
    fn volume(&self) -> f64;
    /// Surface area, mm².
    fn surface_area(&self) -> f64;
    /// Axis-aligned bounding box `(min, max)`, mm.
    fn aabb(&self) -> (Vec3, Vec3);
    /// True when `p` lies inside or on the surface.
    fn contains(&self, p: &Vec3) -> bool;
    /// Distance (mm) from a point inside to the surface. For a point outside the value is
    /// `≤ 0` (for meshes minus the distance; for analytic shapes only its sign is guaranteed),
    /// so `clearance(p) ≥ r > 0` says that the ball of radius `r` about `p` is inside.
    fn clearance(&self, p: &Vec3) -> f64;
    /// The point of the surface closest to `p` (inside or outside), mm.
    fn closest_surface_point(&self, p: &Vec3) -> Vec3;
    /// Surface nodes at spacing `spacing` (mm), deterministic for a given generator state
    /// (see the module docs). Corners first, then edges, then faces.
    fn surface_nodes(&self, spacing: f64, rng: &mut ChaCha8Rng) -> Result<Vec<Vec3>>;
    /// The narrowest gap outside the specimen between two facing parts of its surface that is
    /// narrower than `spacing` (a notch), mm; `None` when there is none. Meshing keeps nodes at
    /// least half of `min(d0, gap)` apart (docs/meshing.md).
    fn thinnest_gap(&self, _spacing: f64) -> Option<f64> {
        None
    }
    /// The smallest radius of curvature (mm) of the smooth, concave parts of the surface (where
    /// a straight chord between two surface nodes runs outside the specimen by its sagitta);
    /// `None` when there is none or the shape handles its curvature itself (the built-in
    /// shapes). Meshing allows the sagitta of a chord of `1.5·h` on such a radius.
    fn concave_radius(&self) -> Option<f64> {
        None
    }
}

/// The default surface-node spacing `h = 1.5·d0` (mm), see the module docs.
pub fn default_surface_spacing(d0: f64) -> f64 {
    1.5 * d0
}

/// Smallest size (mm) [`Shape::parse`] accepts for a specimen dimension: 1 µm. Smaller sizes
/// are unit mistakes (no concrete particle fits) and reach floating-point underflow.
pub const MIN_SIZE: f64 = 1e-3;

/// Largest size (mm) [`Shape::parse`] accepts for a specimen dimension: 1 km.
pub const MAX_SIZE: f64 = 1e6;

/// Builds a domain from a shape name and its sizes (mm), as on the command line:
/// [`Shape::parse`]`(shape, size, mesh)?.`[`domain`](Shape::domain)`()` (`prism` LX,LY,LZ;
/// `cylinder` D,H; `dogbone` W,H,T,G,w; `notched-prism` LX,LY,LZ,b,a; `mesh` no sizes,
/// `mesh` = the STL or OBJ file). Every size must lie in [[`MIN_SIZE`], [`MAX_SIZE`]].
pub fn from_spec(shape: &str, size: &[f64], mesh: Option<&Path>) -> Result<Box<dyn Domain>> {
    Shape::parse(shape, size, mesh)?.domain()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_spec_checks_names_and_counts() {
        assert!(from_spec("prism", &[1.0, 2.0, 3.0], None).is_ok());
        assert!(from_spec("prism", &[1.0, 2.0], None).is_err());
        assert!(from_spec("prism", &[1.0, -2.0, 3.0], None).is_err());
        assert!(from_spec("cylinder", &[10.0, 20.0], None).is_ok());
        assert!(from_spec("dogbone", &[150.0, 150.0, 50.0, 10.0, 60.0], None).is_ok());
        assert!(from_spec("notched-prism", &[100.0, 50.0, 20.0, 5.0, 10.0], None).is_ok());
        assert!(from_spec("sphere", &[1.0], None).is_err());
        assert!(from_spec("mesh", &[], None).is_err());
        let e = from_spec("cube", &[], None).err().unwrap().to_string();
        assert!(e.contains("unknown shape"), "{e}");
    }
}
