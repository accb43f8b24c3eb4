//! Polyhedral cells: volume, mass, first moment and inertia (formulation §5.2).
//!
//! (Placeholder: filled in by the issue that owns this layer.)
