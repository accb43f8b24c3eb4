//! Random sequential addition of particles, largest first (formulation §2).
//!
//! (Placeholder: filled in by the issue that owns this layer.)
