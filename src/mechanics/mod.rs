//! Mechanics: rigid-body kinematics of cells, facet strains, internal forces, masses and
//! stiffness (formulation §4–5).
