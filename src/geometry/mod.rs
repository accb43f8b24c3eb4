//! Geometry: exact predicates, 3D Delaunay tetrahedralization, the LDPM tessellation (12 facets
//! per tetrahedron) and polyhedral cells (formulation §3, §5.2).

pub mod cells;
pub mod delaunay;
pub mod facet;
pub mod hilbert;
pub mod predicates;
pub mod quality;
pub mod region;
pub mod tessellation;
pub mod validate;

pub use facet::{Facet, FacetNormal, FACET_EDGES, FACET_OPPOSITE};
