//! Mechanics: rigid-body kinematics of cells, facet strains, internal forces, masses and
//! stiffness (formulation §4–5).

pub mod kinematics;

pub use kinematics::{
    facet_jump, facet_strain, rigid_map, tet_volumetric_strain, VolumetricStrain,
};
