//! Specimens: the [`Domain`] trait and the built-in shapes, plus surface-node generation
//! (formulation §2.5).
