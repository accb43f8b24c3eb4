//! The LDPM facet law of Cusatis et al. (2011) (formulation §6).
//!
//! (Placeholder: filled in by the issue that owns this layer.)

/// The LDPM 2011 law (placeholder).
#[derive(Clone, Debug)]
pub struct Ldpm2011;
/// Per-facet state of [`Ldpm2011`] (placeholder).
#[derive(Clone, Copy, Debug, Default)]
pub struct Ldpm2011State;
