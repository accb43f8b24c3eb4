//! Layered validity checks of tetrahedralizations and tessellations.
//!
//! (Placeholder: filled in by the issue that owns this layer.)
