//! The virtual laboratory: ready-made experiments composing every layer below.

pub mod axial;
pub mod bending;
pub mod case;
pub mod confined;
pub mod curve;
pub mod elastic_constants;
pub mod estimate;
pub mod generate;
pub mod hydrostatic;
pub mod pressure;
pub mod run;
pub mod single_tet;
pub mod solve;
pub mod triaxial;
pub mod vibration;
pub mod warnings;
