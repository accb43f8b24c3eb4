//! The facet record shared by the tessellation, the mechanics and the file writers.

use crate::math::Vec3;

/// Local vertex pairs `(a, b)` of the 12 facets of a tetrahedron, in Workbench order
/// (formulation §3.3): two facets per edge.
pub const FACET_EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [0, 1],
    [0, 2],
    [0, 2],
    [0, 3],
    [0, 3],
    [1, 2],
    [1, 2],
    [1, 3],
    [1, 3],
    [2, 3],
    [2, 3],
];

/// Local vertex `k` opposite the face that carries each of the 12 facets (formulation §3.3).
pub const FACET_OPPOSITE: [usize; 12] = [2, 3, 1, 3, 1, 2, 0, 3, 0, 2, 0, 1];

/// Which definition of the facet normal and area the mechanics uses (formulation §3.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FacetNormal {
    /// Normal = edge direction, area = projected area `A* = A·|n_f·e_IJ|` (default; all
    /// current reference codes).
    #[default]
    Projected,
    /// Normal = the actual triangle normal (oriented along the edge), area = true area
    /// (the original 2011 paper, unverified).
    Actual,
}

/// One LDPM facet: a triangle `{T, F, E}` of a tetrahedron joining nodes `I < J` (local order).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Facet {
    /// Index of the tetrahedron that contains the facet.
    pub tet: u32,
    /// Global node ids `[I, J]` (I = local vertex a, J = local vertex b of [`FACET_EDGES`]).
    pub nodes: [u32; 2],
    /// Triangle vertices, mm, ordered so that the triangle normal points from I to J.
    pub vertices: [Vec3; 3],
    /// Centroid of the actual triangle, mm (where the displacement jump is evaluated).
    pub centroid: Vec3,
    /// True triangle area, mm².
    pub area: f64,
    /// Projected area `A*` on the plane orthogonal to the edge, mm².
    pub projected_area: f64,
    /// Unit normal of the actual triangle, oriented from I to J.
    pub triangle_normal: Vec3,
    /// Mechanics normal `n` (the edge direction I→J for projected facets).
    pub n: Vec3,
    /// First tangent `m` (unit, orthogonal to `n`; deterministic).
    pub m: Vec3,
    /// Second tangent `l = n × m`.
    pub l: Vec3,
    /// Edge length ℓ = |x_J − x_I|, mm.
    pub length: f64,
    /// Signed sub-volumes `[v_I, v_J]` of the cones from x_I and x_J over the triangle, mm³
    /// (formulation §3.5); they partition the tetrahedron exactly.
    pub sub_volumes: [f64; 2],
}

impl Facet {
    /// Area used by the mechanics for a given normal choice, mm².
    pub fn mechanics_area(&self, normal: FacetNormal) -> f64 {
        match normal {
            FacetNormal::Projected => self.projected_area,
            FacetNormal::Actual => self.area,
        }
    }
}
