//! Solvers: explicit central difference (formulation §7.1) with energy bookkeeping, stable time
//! steps and observers (see docs/solver.md); quasi-static incremental Newton with displacement
//! and indirect control (see docs/solver-quasi-static.md).

pub mod energy;
pub mod explicit;
pub mod linear;
pub mod observer;
pub mod observers;
pub mod quasi_static;
pub mod timestep;

pub use energy::Energy;
pub use explicit::{
    Explicit, ExplicitCheckpoint, ExplicitOptions, ExplicitSummary, MassKind, StepCheck,
};
pub use observer::{EnergyRecorder, Observer, ObserverState, StepContext};
pub use observers::{
    law_fields, progress_lines, Column, CsvHistory, EnergyColumn, Progress, ProgressReport,
    VtuSeries,
};
pub use timestep::{
    gershgorin_omega_max, gershgorin_omega_max_with, gershgorin_rows, power_omega_max,
    selective_mass_factors, stable_time_step,
};
