//! The node set of a mesostructure: surface nodes first, then particles.
//!
//! Surface nodes have diameter 0 in files; in placement and tessellation they act as spheres of
//! the fictitious diameter `1.1·d0` (formulation §2.3, §3.2), `d0` being the nominal minimum
//! particle size of the mix.

use crate::math::Vec3;

/// Nodes (particle centres and surface nodes) with their diameters.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NodeSet {
    /// Node positions, mm. Surface nodes come first (`0..n_surface`).
    pub positions: Vec<Vec3>,
    /// Particle diameters, mm; 0 for surface nodes.
    pub diameters: Vec<f64>,
    /// Number of surface nodes (they occupy the first `n_surface` entries).
    pub n_surface: usize,
    /// Nominal minimum particle size d0 of the mix, mm (sets the surface-node diameter 1.1·d0).
    pub d0: f64,
}

impl NodeSet {
    /// Number of nodes (surface nodes and particles).
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Number of particles (nodes with a diameter).
    pub fn n_particles(&self) -> usize {
        self.len() - self.n_surface
    }

    /// Diameter used by the tessellation for node `i`, mm: the particle diameter, or `1.1·d0`
    /// for a surface node (formulation §3.2).
    pub fn tessellation_diameter(&self, i: usize) -> f64 {
        if i < self.n_surface || self.diameters[i] <= 0.0 {
            1.1 * self.d0
        } else {
            self.diameters[i]
        }
    }

    /// Tessellation radii of all nodes, mm (half of [`NodeSet::tessellation_diameter`]).
    pub fn tessellation_radii(&self) -> Vec<f64> {
        (0..self.len())
            .map(|i| 0.5 * self.tessellation_diameter(i))
            .collect()
    }
}
