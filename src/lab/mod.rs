//! The virtual laboratory: ready-made experiments composing every layer below.

pub mod case;
pub mod single_tet;
