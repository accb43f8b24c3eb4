//! The Mesostructure: nodes, tets, facets and cells of a specimen.
//!
//! (Placeholder: filled in by the issue that owns this layer.)
