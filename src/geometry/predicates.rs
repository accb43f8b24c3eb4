//! Exact orientation and in-sphere predicates with one sign convention.
//!
//! (Placeholder: filled in by the issue that owns this layer.)
