//! Linear elastic facets (formulation §6.1).
//!
//! (Placeholder: filled in by the issue that owns this layer.)

/// Linear elastic facet law (placeholder).
#[derive(Clone, Copy, Debug)]
pub struct Elastic;
