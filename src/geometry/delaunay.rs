//! Incremental 3D Delaunay tetrahedralization on exact predicates.
//!
//! (Placeholder: filled in by the issue that owns this layer.)
