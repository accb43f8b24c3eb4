//! Parameters of the LDPM 2011 law (formulation §6.6, §8).
//!
//! (Placeholder: filled in by the issue that owns this layer.)

/// Parameters (placeholder).
#[derive(Clone, Debug)]
pub struct Ldpm2011Params;
/// Variants (placeholder).
#[derive(Clone, Copy, Debug)]
pub struct LawVariants;
