//! Built-in observers: history rows to CSV ([`CsvHistory`]), VTU/PVD time series for ParaView
//! ([`VtuSeries`]) and a progress reporter with steps/s and ETA ([`Progress`]). Compose them
//! with tuples: `(a, b)` and `&mut o` are observers too (see [`super::observer`]).

mod csv;
mod progress;
mod vtu_series;

pub use csv::{Column, CsvHistory, EnergyColumn};
pub use progress::{progress_lines, Progress, ProgressReport};
pub use vtu_series::{law_fields, VtuSeries};
