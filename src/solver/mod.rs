//! Solvers: explicit central difference and quasi-static Newton (formulation §7).

pub mod linear;
pub mod quasi_static;
