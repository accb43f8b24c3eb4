//! Solvers: explicit central difference (formulation §7.1) with energy bookkeeping, stable time
//! steps and observers. See docs/solver.md.

pub mod energy;
pub mod explicit;
pub mod observer;
pub mod timestep;

pub use energy::Energy;
pub use explicit::{Explicit, ExplicitCheckpoint, ExplicitOptions, ExplicitSummary, MassKind};
pub use observer::{EnergyRecorder, Observer, StepContext};
pub use timestep::{
    gershgorin_omega_max, gershgorin_omega_max_with, power_omega_max, stable_time_step,
};
