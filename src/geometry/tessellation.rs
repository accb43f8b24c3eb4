//! The LDPM tessellation: edge, face and tet points and the 12 facets of a tet (formulation §3.2–3.5).
//!
//! (Placeholder: filled in by the issue that owns this layer.)
