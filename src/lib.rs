//! # ldpm — the Lattice Discrete Particle Model for concrete
//!
//! A Rust implementation of the Lattice Discrete Particle Model (LDPM) of Cusatis, Pelessone and
//! Mencarelli (2011): from a concrete mix design to particles, tessellation, facet constitutive
//! laws, solvers and a virtual laboratory of standard tests.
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
