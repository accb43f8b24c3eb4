//! The virtual laboratory: ready-made experiments composing every layer below.

pub mod case;
pub mod generate;
pub mod single_tet;
