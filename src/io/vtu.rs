//! VTU (VTK XML unstructured grid, ASCII) and PVD (time series) writers for ParaView.
//!
//! [`VtuWriter`] holds points, cells and named point/cell data arrays and writes one `.vtu`
//! file; the solvers can reuse it for time series of node displacements and rotations or facet
//! fields, and list the files with [`write_pvd`]. Ready-made writers: [`write_particles`]
//! (points with their diameter), [`write_tets`] and [`write_facets`] (triangles with area,
//! projected area and the node pair they join, plus caller-supplied per-facet fields).
//!
//! Reals are written with the shortest round-trip representation ([`super::fmt_real`]).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::fmt_real;
use crate::error::{Error, Result};
use crate::geometry::facet::Facet;
use crate::math::Vec3;
use crate::nodes::NodeSet;

/// VTK cell types used by ldpm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellType {
    /// `VTK_VERTEX` (1 point).
    Vertex,
    /// `VTK_LINE` (2 points).
    Line,
    /// `VTK_TRIANGLE` (3 points).
    Triangle,
    /// `VTK_TETRA` (4 points).
    Tetra,
}

impl CellType {
    /// The VTK type id.
    pub fn vtk_id(self) -> u8 {
        match self {
            CellType::Vertex => 1,
            CellType::Line => 3,
            CellType::Triangle => 5,
            CellType::Tetra => 10,
        }
    }

    /// Number of points of the cell.
    pub fn n_points(self) -> usize {
        match self {
            CellType::Vertex => 1,
            CellType::Line => 2,
            CellType::Triangle => 3,
            CellType::Tetra => 4,
        }
    }
}

/// Values of a data array.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `Float64` values.
    F64(Vec<f64>),
    /// `Int64` values.
    I64(Vec<i64>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::I64(v) => v.len(),
        }
    }
}

/// A named data array with `components` values per point or per cell (flattened).
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    /// Array name shown in ParaView.
    pub name: String,
    /// Components per tuple (1 scalar, 3 vector, ...).
    pub components: usize,
    /// Flattened values, `components` per tuple.
    pub values: Values,
}

/// An unstructured grid to be written as one `.vtu` file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtuWriter {
    points: Vec<Vec3>,
    connectivity: Vec<u64>,
    offsets: Vec<u64>,
    types: Vec<u8>,
    point_data: Vec<DataArray>,
    cell_data: Vec<DataArray>,
}

impl VtuWriter {
    /// A grid over the given points (mm).
    pub fn new(points: Vec<Vec3>) -> Self {
        VtuWriter {
            points,
            ..Default::default()
        }
    }

    /// Number of points.
    pub fn n_points(&self) -> usize {
        self.points.len()
    }

    /// Number of cells added so far.
    pub fn n_cells(&self) -> usize {
        self.types.len()
    }

    /// Adds one cell; errors if the point count does not fit the type or an id is out of range.
    pub fn add_cell(&mut self, cell_type: CellType, ids: &[u32]) -> Result<()> {
        if ids.len() != cell_type.n_points() {
            return Err(Error::Invalid(format!(
                "VTU cell {:?} needs {} point ids, got {}",
                cell_type,
                cell_type.n_points(),
                ids.len()
            )));
        }
        if let Some(&bad) = ids.iter().find(|&&i| i as usize >= self.points.len()) {
            return Err(Error::Invalid(format!(
                "VTU cell refers to point {bad}, but there are only {} points",
                self.points.len()
            )));
        }
        self.connectivity.extend(ids.iter().map(|&i| i as u64));
        self.offsets.push(self.connectivity.len() as u64);
        self.types.push(cell_type.vtk_id());
        Ok(())
    }

    /// Adds one cell of type `cell_type` per chunk of `ids`.
    pub fn add_cells(&mut self, cell_type: CellType, ids: &[u32]) -> Result<()> {
        if ids.len() % cell_type.n_points() != 0 {
            return Err(Error::Invalid(format!(
                "{} point ids is not a multiple of {} for {:?} cells",
                ids.len(),
                cell_type.n_points(),
                cell_type
            )));
        }
        for c in ids.chunks(cell_type.n_points()) {
            self.add_cell(cell_type, c)?;
        }
        Ok(())
    }

    /// Adds a point data array (`components` values per point).
    pub fn point_data(&mut self, name: &str, components: usize, values: Values) -> Result<()> {
        check_array(name, components, &values, self.points.len(), "point")?;
        self.point_data.push(DataArray {
            name: name.to_string(),
            components,
            values,
        });
        Ok(())
    }

    /// Adds a cell data array (`components` values per cell, for the cells added so far).
    pub fn cell_data(&mut self, name: &str, components: usize, values: Values) -> Result<()> {
        check_array(name, components, &values, self.n_cells(), "cell")?;
        self.cell_data.push(DataArray {
            name: name.to_string(),
            components,
            values,
        });
        Ok(())
    }

    /// Adds a scalar point field.
    pub fn point_scalars(&mut self, name: &str, values: &[f64]) -> Result<()> {
        self.point_data(name, 1, Values::F64(values.to_vec()))
    }

    /// Adds a 3-vector point field (e.g. displacement, mm, or rotation, rad).
    pub fn point_vectors(&mut self, name: &str, values: &[Vec3]) -> Result<()> {
        self.point_data(name, 3, Values::F64(flatten(values)))
    }

    /// Adds a scalar cell field.
    pub fn cell_scalars(&mut self, name: &str, values: &[f64]) -> Result<()> {
        self.cell_data(name, 1, Values::F64(values.to_vec()))
    }

    /// Adds a 3-vector cell field.
    pub fn cell_vectors(&mut self, name: &str, values: &[Vec3]) -> Result<()> {
        self.cell_data(name, 3, Values::F64(flatten(values)))
    }

    /// Writes the grid as XML to any writer.
    pub fn write_to(&self, w: &mut impl Write) -> std::io::Result<()> {
        for a in self.point_data.iter().chain(&self.cell_data) {
            if a.name.contains(['"', '<', '>', '&']) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("VTU array name {:?} contains XML markup characters", a.name),
                ));
            }
        }
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        )?;
        writeln!(w, "  <UnstructuredGrid>")?;
        writeln!(
            w,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.n_cells()
        )?;
        writeln!(w, "      <Points>")?;
        write_array(w, "Float64", "Points", 3, self.points.len() * 3, |w| {
            for p in &self.points {
                write!(w, " {} {} {}", fmt_real(p.x), fmt_real(p.y), fmt_real(p.z))?;
            }
            Ok(())
        })?;
        writeln!(w, "      </Points>")?;
        writeln!(w, "      <Cells>")?;
        write_ints(w, "Int64", "connectivity", 1, &self.connectivity)?;
        write_ints(w, "Int64", "offsets", 1, &self.offsets)?;
        let types: Vec<u64> = self.types.iter().map(|&t| t as u64).collect();
        write_ints(w, "UInt8", "types", 1, &types)?;
        writeln!(w, "      </Cells>")?;
        for (tag, arrays) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            if arrays.is_empty() {
                continue;
            }
            writeln!(w, "      <{tag}>")?;
            for a in arrays {
                match &a.values {
                    Values::F64(v) => {
                        write_array(w, "Float64", &a.name, a.components, v.len(), |w| {
                            for x in v {
                                write!(w, " {}", fmt_real(*x))?;
                            }
                            Ok(())
                        })?
                    }
                    Values::I64(v) => {
                        write_array(w, "Int64", &a.name, a.components, v.len(), |w| {
                            for x in v {
                                write!(w, " {x}")?;
                            }
                            Ok(())
                        })?
                    }
                }
            }
            writeln!(w, "      </{tag}>")?;
        }
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </UnstructuredGrid>")?;
        writeln!(w, "</VTKFile>")?;
        Ok(())
    }

    /// Writes the grid to `path` (parent directories created).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        write_file(path, |w| self.write_to(w))
    }
}

fn check_array(name: &str, components: usize, values: &Values, n: usize, kind: &str) -> Result<()> {
    if components == 0 || values.len() != components * n {
        return Err(Error::Invalid(format!(
            "VTU {kind} array '{name}': {} values for {n} {kind}s × {components} components",
            values.len()
        )));
    }
    Ok(())
}

fn flatten(v: &[Vec3]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// One `<DataArray>` element; `body` writes the values, each preceded by a space.
fn write_array<W: Write>(
    w: &mut W,
    ty: &str,
    name: &str,
    components: usize,
    _n_values: usize,
    body: impl FnOnce(&mut W) -> std::io::Result<()>,
) -> std::io::Result<()> {
    write!(
        w,
        "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"ascii\">\n         "
    )?;
    body(w)?;
    writeln!(w, "\n        </DataArray>")
}

fn write_ints<W: Write>(
    w: &mut W,
    ty: &str,
    name: &str,
    components: usize,
    v: &[u64],
) -> std::io::Result<()> {
    write_array(w, ty, name, components, v.len(), |w| {
        for x in v {
            write!(w, " {x}")?;
        }
        Ok(())
    })
}

fn write_file(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
    }
    let file = File::create(path).map_err(|e| Error::io(path, e))?;
    let mut w = BufWriter::new(file);
    body(&mut w).map_err(|e| Error::io(path, e))?;
    w.flush().map_err(|e| Error::io(path, e))
}

/// Writes a PVD collection listing `(time, file)` entries (time in s; file names relative to
/// the PVD file's directory, as ParaView resolves them).
pub fn write_pvd(path: impl AsRef<Path>, entries: &[(f64, String)]) -> Result<()> {
    let path = path.as_ref();
    for (t, f) in entries {
        if !t.is_finite() {
            return Err(Error::param("PVD time", t, "must be finite"));
        }
        if f.contains(['"', '<', '>', '&']) {
            return Err(Error::Invalid(format!(
                "PVD file name {f:?} contains XML markup characters"
            )));
        }
    }
    write_file(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for (t, f) in entries {
            writeln!(
                w,
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{f}\"/>",
                fmt_real(*t)
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
}

/// Particles (and surface nodes) as vertex cells with point data `diameter` (mm; 0 for
/// surface nodes), `tessellation_diameter` (mm) and `surface` (1 for surface nodes).
pub fn particles_grid(nodes: &NodeSet) -> Result<VtuWriter> {
    let n = nodes.len();
    if nodes.diameters.len() != n {
        return Err(Error::Invalid(format!(
            "node set has {n} positions but {} diameters",
            nodes.diameters.len()
        )));
    }
    let mut g = VtuWriter::new(nodes.positions.clone());
    let ids: Vec<u32> = (0..n as u32).collect();
    g.add_cells(CellType::Vertex, &ids)?;
    let d: Vec<f64> = (0..n)
        .map(|i| {
            if i < nodes.n_surface {
                0.0
            } else {
                nodes.diameters[i]
            }
        })
        .collect();
    g.point_scalars("diameter", &d)?;
    let td: Vec<f64> = (0..n).map(|i| nodes.tessellation_diameter(i)).collect();
    g.point_scalars("tessellation_diameter", &td)?;
    let s = (0..n).map(|i| (i < nodes.n_surface) as i64).collect();
    g.point_data("surface", 1, Values::I64(s))?;
    Ok(g)
}

/// Writes [`particles_grid`] to `path`.
pub fn write_particles(path: impl AsRef<Path>, nodes: &NodeSet) -> Result<()> {
    particles_grid(nodes)?.write(path)
}

/// Tets as `VTK_TETRA` cells over the node positions, with cell data `volume` (|V|, mm³).
pub fn tets_grid(positions: &[Vec3], tets: &[[u32; 4]]) -> Result<VtuWriter> {
    let mut g = VtuWriter::new(positions.to_vec());
    let ids: Vec<u32> = tets.iter().flatten().copied().collect();
    g.add_cells(CellType::Tetra, &ids)?;
    let vol: Vec<f64> = tets
        .iter()
        .map(|t| {
            crate::geometry::tessellation::tet_signed_volume(&t.map(|i| positions[i as usize]))
                .abs()
        })
        .collect();
    g.cell_scalars("volume", &vol)?;
    Ok(g)
}

/// Writes [`tets_grid`] to `path`.
pub fn write_tets(path: impl AsRef<Path>, positions: &[Vec3], tets: &[[u32; 4]]) -> Result<()> {
    tets_grid(positions, tets)?.write(path)
}

/// A per-facet field for [`facets_grid`]: scalars or 3-vectors, one per facet.
#[derive(Clone, Copy, Debug)]
pub enum FacetField<'a> {
    /// One scalar per facet.
    Scalar(&'a [f64]),
    /// One 3-vector per facet.
    Vector(&'a [Vec3]),
}

/// Facets as triangles (3 own points each) with cell data `area` (true, mm²),
/// `projected_area` (mm²), `nodes` (the pair I, J), `tet`, `normal` (mechanics normal) and the
/// caller's named per-facet `fields` (e.g. crack opening, damage).
pub fn facets_grid(facets: &[Facet], fields: &[(&str, FacetField<'_>)]) -> Result<VtuWriter> {
    if 3 * facets.len() > u32::MAX as usize {
        return Err(Error::Invalid(format!(
            "too many facets ({}) for VTU ids",
            facets.len()
        )));
    }
    let pts: Vec<Vec3> = facets.iter().flat_map(|f| f.vertices).collect();
    let mut g = VtuWriter::new(pts);
    let ids: Vec<u32> = (0..3 * facets.len() as u32).collect();
    g.add_cells(CellType::Triangle, &ids)?;
    g.cell_scalars("area", &facets.iter().map(|f| f.area).collect::<Vec<_>>())?;
    g.cell_scalars(
        "projected_area",
        &facets.iter().map(|f| f.projected_area).collect::<Vec<_>>(),
    )?;
    g.cell_data(
        "nodes",
        2,
        Values::I64(facets.iter().flat_map(|f| f.nodes.map(i64::from)).collect()),
    )?;
    g.cell_data(
        "tet",
        1,
        Values::I64(facets.iter().map(|f| f.tet as i64).collect()),
    )?;
    g.cell_vectors("normal", &facets.iter().map(|f| f.n).collect::<Vec<_>>())?;
    for (name, field) in fields {
        match field {
            FacetField::Scalar(v) => g.cell_scalars(name, v)?,
            FacetField::Vector(v) => g.cell_vectors(name, v)?,
        }
    }
    Ok(g)
}

/// Writes [`facets_grid`] to `path`.
pub fn write_facets(
    path: impl AsRef<Path>,
    facets: &[Facet],
    fields: &[(&str, FacetField<'_>)],
) -> Result<()> {
    facets_grid(facets, fields)?.write(path)
}
