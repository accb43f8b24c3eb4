//! Mechanics: rigid-body kinematics of cells, facet strains, internal forces, masses and
//! stiffness (formulation §4–5).
//!
//! - [`kinematics`]: the rigid map `A_I`, facet jumps and strains, tet volumetric strain (§4);
//! - [`Model`]: the assembled model with per-facet law states, internal forces (§5.1),
//!   commit/revert of trial states, energies (§5.3); [`Model::from_mesostructure`] builds one
//!   from a [`crate::mesostructure::Mesostructure`] with its cell masses;
//! - [`stiffness`]: facet 12×12 stiffness and sparse assembly;
//! - [`stress`]: Love–Weber macroscopic stress (§5.3).

mod build;
pub mod kinematics;
pub mod model;
pub mod stiffness;
pub mod stress;

pub use kinematics::{
    facet_jump, facet_strain, rigid_map, tet_volumetric_strain, VolumetricStrain,
};
pub use model::{Masses, Model, ModelOptions};
pub use stiffness::{CsrMatrix, Tangent};
pub mod bc;
pub mod tie;
pub use bc::{
    nodes_in_box, nodes_on_plane, resultant, select_nodes, BoundaryConditions, Constraint, Dof,
    History, Load, Prescribed,
};
pub use tie::{moment_about, NormalSupport, RefMotion, RigidTie};
