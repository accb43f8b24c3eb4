//! Built-in observers: history rows to CSV ([`CsvHistory`]), VTU/PVD time series for ParaView
//! ([`VtuSeries`]) and a progress reporter with steps/s and ETA ([`Progress`]). Compose them
//! with tuples: `(a, b)` and `&mut o` are observers too (see [`super::observer`]).
//!
//! A compression test recording a CSV history, ParaView frames and progress lines:
//!
//! ```no_run
//! use ldpm::lab::axial::{axial_boundary_conditions, model_from_mesostructure, Platens};
//! use ldpm::law::{Ldpm2011, Ldpm2011Params};
//! use ldpm::mechanics::{History, Prescribed};
//! use ldpm::mesostructure::Mesostructure;
//! use ldpm::solver::{
//!     progress_lines, Column, CsvHistory, EnergyColumn, Explicit, ExplicitOptions, VtuSeries,
//! };
//! use ldpm::specimen::SpecimenSpec;
//!
//! fn main() -> ldpm::Result<()> {
//!     let spec = SpecimenSpec::benchmark_prism(50.0, 50.0, 50.0)?;
//!     let (meso, _) = Mesostructure::generate(&spec, 1)?;
//!     let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026())?;
//!     let mut model = model_from_mesostructure(&meso, law)?;
//!     // Sliding platens; the top one moves down at 2.5 mm/s after a 4 ms ramp.
//!     let motion = Prescribed::Velocity(History::Ramp { value: -2.5, t0: 0.004 });
//!     let ax = axial_boundary_conditions(&meso.nodes.positions, Platens::Sliding, &motion)?;
//!     let (bcs, top) = (ax.bcs, ax.platen_reactions);
//!     let opts = ExplicitOptions { mass_scaling: 100.0, energy_every: 10, ..Default::default() };
//!     let mut run = Explicit::new(&mut model, bcs, opts)?;
//!     let file = std::fs::File::create("history.csv").map_err(|e| ldpm::Error::io("history.csv", e))?;
//!     let columns = vec![
//!         Column::Time,
//!         Column::ReactionSum { name: "platen_force".into(), constraints: top },
//!         Column::Energy(EnergyColumn::Dissipated),
//!     ];
//!     let mut csv = CsvHistory::new(std::io::BufWriter::new(file), columns, 100)?;
//!     let mut vtu = VtuSeries::new("vtu".as_ref(), &meso.nodes, &meso.facets, 2000)?;
//!     let mut progress = progress_lines(std::io::stderr(), 0.09, 1000)?;
//!     run.run_until(&mut model, 0.09, &mut (&mut csv, &mut vtu, &mut progress))?;
//!     csv.into_inner()?;
//!     println!("{} frames: {:?}", vtu.frames(), vtu.finish()?.last());
//!     Ok(())
//! }
//! ```

mod csv;
mod progress;
mod vtu_series;

pub use csv::{Column, CsvHistory, EnergyColumn};
pub use progress::{progress_lines, Progress, ProgressReport};
pub use vtu_series::{law_fields, VtuSeries};
