//! Solvers: explicit central difference and quasi-static Newton (formulation §7).
