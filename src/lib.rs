//! # ldpm — the Lattice Discrete Particle Model for concrete
//!
//! A Rust implementation of the Lattice Discrete Particle Model (LDPM) of Cusatis, Pelessone and
//! Mencarelli (2011): from a concrete mix design to particles, tessellation, facet constitutive
//! laws, solvers and a virtual laboratory of standard tests.
//!
//! Section references in these docs resolve in the repository: a bare "§x.y" or a "formulation
//! §x.y" is a section of `docs/formulation.md` (the model as this crate implements it), a
//! "benchmarks.md §n" one of `docs/benchmarks.md` (the benchmark cases and reference figures),
//! and "validation.md §n" one of `docs/validation.md`.
//!
//! ## The pipeline, layer by layer
//!
//! ```text
//!  lab          ready-made experiments (compression, tension, vibration, single tet, ...)
//!  solver       explicit central difference, quasi-static Newton, observers
//!  mechanics    rigid-body kinematics, facet strains, internal forces, masses, stiffness
//!  law          FacetLaw trait, Elastic, Ldpm2011 and its parameters
//!  mesostructure  nodes + tets + facets + cells, Workbench import/export
//!  geometry     exact predicates, Delaunay, tessellation, cells
//!  placement    random sequential addition, largest first
//!  domain       specimens (prism, cylinder, dogbone, notched prism, mesh), surface nodes
//!  psd          size distributions, mix design, sampling
//!  io / error / math   files, the one Error type, vector aliases
//! ```
//!
//! Each layer depends only on the layers below it and can be used on its own.
//!
//! ## Example: a virtual compression test in a few lines
//!
//! ```no_run
//! use ldpm::prelude::*;
//!
//! # fn main() -> ldpm::Result<()> {
//! // mix design → particles → Delaunay → tessellation → cells (50 mm cube, 6–12 mm mix)
//! let spec = SpecimenSpec::benchmark_prism(50.0, 50.0, 50.0)?;
//! let (meso, _) = Mesostructure::generate(&spec, 1)?;
//! // the LDPM facet law with the 2026 benchmark parameters
//! let law = Ldpm2011::new(Ldpm2011Params::preset("benchmark-2026")?)?;
//! // unconfined compression between sliding platens, explicit dynamics, mass scaling 100
//! let test = AxialTest {
//!     direction: Direction::Compression,
//!     platens: Platens::Sliding,
//!     velocity: 2.5,    // mm/s
//!     ramp_time: 0.004, // s
//!     end_time: 0.09,   // s
//!     area: 2500.0,     // mm²
//!     rows: 1000,
//!     vtu_every: 0,
//!     stop_below_peak_fraction: 0.0,
//! };
//! let opts = ExplicitOptions { mass_scaling: 100.0, ..ExplicitOptions::default() };
//! let result = run_axial(&meso, law, &test, opts, None)?;
//! println!("peak stress {:.1} MPa", result.summary.peak_stress);
//! # Ok(())
//! # }
//! ```
//!
//! ## Units
//!
//! Lengths in mm, forces in N, stresses and moduli in MPa (N/mm²), time in s, mass in tonnes and
//! density in t/mm³ (ρ ≈ 2.4e-9). The one exception is the mix design, whose cement content is in
//! kg/m³ as on a batch sheet.

#![warn(missing_docs)]

pub mod domain;
pub mod error;
pub mod geometry;
pub mod io;
pub mod lab;
pub mod law;
pub mod math;
pub mod mechanics;
pub mod mesostructure;
pub mod nodes;
pub mod placement;
pub mod psd;
pub mod solver;
pub mod specimen;

pub use error::{Error, Result};

/// The crates whose types the public API makes a user name, at the versions this crate is
/// built with: `nalgebra` (vectors, [`math::Vec3`], [`math::Vec6`]), `rand` (the portable
/// `rand::rngs::ChaCha8Rng` that [`placement::place`] takes) and `serde` (a custom law's
/// [`law::FacetLaw::State`] must be `Serialize + DeserializeOwned`; derive it with
/// `#[derive(ldpm::serde::Serialize, ldpm::serde::Deserialize)]` and
/// `#[serde(crate = "ldpm::serde")]` without a serde dependency of your own).
pub use nalgebra;
pub use rand;
pub use serde;

/// The items most programs name: `use ldpm::prelude::*;` covers the examples of the README
/// and of this page (generate a mesostructure, pick or write a facet law, build a model, run
/// a solver or a lab test, observe it).
pub mod prelude {
    pub use crate::domain::Shape;
    pub use crate::error::{Error, Result};
    pub use crate::lab::axial::{run_axial, AxialTest, Direction, Platens};
    pub use crate::law::{Elastic, FacetInfo, FacetLaw, FacetStrain, Ldpm2011, Ldpm2011Params};
    pub use crate::math::{Vec3, Vec6};
    pub use crate::mechanics::{BoundaryConditions, Dof, History, Model, ModelOptions};
    pub use crate::mesostructure::Mesostructure;
    pub use crate::solver::quasi_static::{QuasiStatic, QuasiStaticOptions};
    pub use crate::solver::{Explicit, ExplicitOptions, Observer, StepContext};
    pub use crate::specimen::SpecimenSpec;
}
