//! The Mesostructure: nodes, tets, facets and cells of a specimen.
//!
//! A [`Mesostructure`] is the product of generation (particles + surface nodes → Delaunay →
//! tessellation → cells) and the input of the mechanics. It is plain serialisable data and can
//! be imported from / exported to the Chrono Workbench files ([`crate::io::workbench`]) and
//! written for ParaView ([`crate::io::vtu`]).
//!
//! Construction paths:
//! * [`Mesostructure::from_parts`]: any nodes with diameters and any tets (tessellated here);
//! * [`Mesostructure::read_workbench`]: a Workbench particle + tet file pair (re-tessellated);
//! * `Mesostructure::generate(specimen, seed)`: the one-call pipeline from a specimen
//!   description, composed from the domain, placement and Delaunay layers (to be added where
//!   marked below).

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::cells::Cells;
use crate::geometry::facet::{Facet, FacetNormal};
use crate::geometry::tessellation::{checked_tet, tessellate, tet_signed_volume, validate_nodes};
use crate::io::{vtu, workbench};
use crate::nodes::NodeSet;

/// Nodes, tets, facets and cells of one specimen.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Mesostructure {
    /// Node positions and diameters (surface nodes first).
    pub nodes: NodeSet,
    /// Tetrahedra as zero-based node ids.
    pub tets: Vec<[u32; 4]>,
    /// 12 facets per tet, tet by tet (Workbench order, formulation §3.3).
    pub facets: Vec<Facet>,
    /// Cell volumes and masses per node (formulation §5.2).
    pub cells: Cells,
    /// Normal/area definition the facets were built with (formulation §3.4).
    pub normal: FacetNormal,
    /// Mass density used for the cell masses, t/mm³.
    pub density: f64,
}

/// Counts and volume sums of a [`Mesostructure`] (for summaries and regression checks).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MesostructureSummary {
    /// All nodes.
    pub nodes: usize,
    /// Surface nodes.
    pub surface_nodes: usize,
    /// Particles.
    pub particles: usize,
    /// Tetrahedra.
    pub tets: usize,
    /// Facets (12 per tet).
    pub facets: usize,
    /// Σ |V_tet|, mm³.
    pub tet_volume_sum: f64,
    /// Σ cell volumes, mm³ (equal to `tet_volume_sum` up to round-off).
    pub cell_volume_sum: f64,
}

impl Mesostructure {
    /// Tessellates `tets` over `nodes` with the given normal definition and computes the cells
    /// with density `rho` (t/mm³, e.g. 2.4e-9).
    ///
    /// Errors: invalid nodes, out-of-range ids or flat tets ([`tessellate`]), invalid `rho`.
    pub fn from_parts(
        nodes: NodeSet,
        tets: Vec<[u32; 4]>,
        normal: FacetNormal,
        rho: f64,
    ) -> Result<Self> {
        let facets = tessellate(&nodes, &tets, normal)?;
        let cells = Cells::compute(&nodes.positions, &facets, rho)?;
        Ok(Mesostructure {
            nodes,
            tets,
            facets,
            cells,
            normal,
            density: rho,
        })
    }

    /// Builds a mesostructure from given facets (for instance read from a Workbench facet file
    /// with [`workbench::facets_from_rows`]) instead of tessellating.
    ///
    /// Errors: invalid nodes or tets, a facet count other than `12 · tets.len()`, facets naming
    /// unknown nodes, invalid `rho`.
    pub fn from_facets(
        nodes: NodeSet,
        tets: Vec<[u32; 4]>,
        facets: Vec<Facet>,
        normal: FacetNormal,
        rho: f64,
    ) -> Result<Self> {
        validate_nodes(&nodes)?;
        for (t, tet) in tets.iter().enumerate() {
            checked_tet(&nodes.positions, t, tet)?;
        }
        if facets.len() != 12 * tets.len() {
            return Err(Error::Invalid(format!(
                "{} facets given for {} tets (expected {})",
                facets.len(),
                tets.len(),
                12 * tets.len()
            )));
        }
        let cells = Cells::compute(&nodes.positions, &facets, rho)?;
        Ok(Mesostructure {
            nodes,
            tets,
            facets,
            cells,
            normal,
            density: rho,
        })
    }

    // `pub fn generate(specimen: &Specimen, seed: u64) -> Result<Self>` goes here: sample the
    // diameters (psd), place them with the surface nodes (domain, placement), run the Delaunay
    // (geometry::delaunay) and finish with `Mesostructure::from_parts`.

    /// Σ |V_tet| over all tets, mm³.
    pub fn tet_volume_sum(&self) -> f64 {
        self.tets
            .iter()
            .map(|t| tet_signed_volume(&t.map(|i| self.nodes.positions[i as usize])).abs())
            .sum()
    }

    /// Σ of the cell volumes, mm³.
    pub fn cell_volume_sum(&self) -> f64 {
        self.cells.total_volume()
    }

    /// Counts and volume sums.
    pub fn summary(&self) -> MesostructureSummary {
        MesostructureSummary {
            nodes: self.nodes.len(),
            surface_nodes: self.nodes.n_surface,
            particles: self.nodes.n_particles(),
            tets: self.tets.len(),
            facets: self.facets.len(),
            tet_volume_sum: self.tet_volume_sum(),
            cell_volume_sum: self.cell_volume_sum(),
        }
    }

    /// Reads a Workbench particle file (`n x y z d`, d = 0 for surface nodes) and tet file from
    /// `dir` (`<prefix>-data-particles.dat`, `<prefix>-data-tets.dat`) and re-tessellates with
    /// the nominal minimum size `d0` (mm), the normal definition and density `rho` (t/mm³).
    ///
    /// The mesh is validated like a generated one ([`workbench::validate_mesh`]: no empty,
    /// duplicated, flat or overlapping tets, no holes inside, d0 no larger than the smallest
    /// particle) and every cell must have a positive volume
    /// ([`workbench::check_cell_volumes`]).
    pub fn read_workbench(
        dir: impl AsRef<Path>,
        prefix: &str,
        d0: f64,
        normal: FacetNormal,
        rho: f64,
    ) -> Result<Self> {
        let dir = dir.as_ref();
        let nodes = workbench::read_particles(workbench::file_path(dir, prefix, "particles"))?
            .into_node_set(d0)?;
        let tets_path = workbench::file_path(dir, prefix, "tets");
        let tets = workbench::read_tets(&tets_path)?;
        workbench::validate_mesh(&tets_path, &nodes, &tets)?;
        let meso = Mesostructure::from_parts(nodes, tets, normal, rho)?;
        workbench::check_cell_volumes(&meso.nodes, &meso.cells.volume)?;
        Ok(meso)
    }

    /// Writes the five Workbench files `<prefix>-data-{nodes,particles,tets,facets,
    /// facetsVertices}.dat` into `dir` (created if missing); returns their paths.
    ///
    /// The facet file always has Workbench semantics (normal = edge direction, projected
    /// area): a mesostructure built with [`FacetNormal::Actual`] is written with the
    /// edge-direction frame.
    pub fn write_workbench(&self, dir: impl AsRef<Path>, prefix: &str) -> Result<Vec<PathBuf>> {
        workbench::write_all(dir, prefix, &self.nodes, &self.tets, &self.facets)
    }

    /// Writes `<prefix>-particles.vtu`, `<prefix>-tets.vtu` and `<prefix>-facets.vtu` into `dir`
    /// (created if missing) for ParaView; returns their paths.
    pub fn write_vtu(&self, dir: impl AsRef<Path>, prefix: &str) -> Result<Vec<PathBuf>> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let p = dir.join(format!("{prefix}-particles.vtu"));
        vtu::write_particles(&p, &self.nodes)?;
        let t = dir.join(format!("{prefix}-tets.vtu"));
        vtu::write_tets(&t, &self.nodes.positions, &self.tets)?;
        let f = dir.join(format!("{prefix}-facets.vtu"));
        vtu::write_facets(&f, &self.facets, &[])?;
        Ok(vec![p, t, f])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    #[test]
    fn from_parts_cell_volumes_sum_to_tet_volumes() {
        // Two tets sharing a face; node 4 has d = 0 and acts with 1.1·d0.
        let nodes = NodeSet {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
                Vec3::new(0.0, 0.0, 10.0),
                Vec3::new(7.0, 7.0, 7.0),
            ],
            diameters: vec![4.0, 3.0, 2.5, 5.0, 0.0],
            n_surface: 0,
            d0: 2.0,
        };
        let m = Mesostructure::from_parts(
            nodes,
            vec![[0, 1, 2, 3], [1, 3, 2, 4]],
            FacetNormal::Projected,
            2.4e-9,
        )
        .unwrap();
        let s = m.summary();
        assert_eq!((s.tets, s.facets, s.nodes), (2, 24, 5));
        let v1 = 1000.0 / 6.0;
        // Second tet: (1,3,2,4) = det of (x3-x1, x2-x1, x4-x1).
        let d = Vec3::new(-10.0, 0.0, 10.0)
            .dot(&Vec3::new(-10.0, 10.0, 0.0).cross(&Vec3::new(-3.0, 7.0, 7.0)));
        let v2 = d.abs() / 6.0;
        assert!((s.tet_volume_sum - (v1 + v2)).abs() < 1e-12 * v1);
        assert!((s.cell_volume_sum - (v1 + v2)).abs() < 1e-12 * v1);
        let json = serde_json::to_string(&m).unwrap();
        let back: Mesostructure = serde_json::from_str(&json).unwrap();
        assert_eq!(back.tets, m.tets);
        assert_eq!(back.facets.len(), 24);
        let dir = std::env::temp_dir().join(format!("ldpm-meso-{}", std::process::id()));
        let files = m.write_vtu(&dir, "m").unwrap();
        assert_eq!(files.len(), 3);
        let facets_vtu = std::fs::read_to_string(&files[2]).unwrap();
        assert!(facets_vtu.contains("NumberOfPoints=\"72\" NumberOfCells=\"24\""));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
