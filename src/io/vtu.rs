//! VTU (VTK XML unstructured grid) and PVD (time series) writers for ParaView.
//!
//! [`VtuWriter`] holds points, cells and named point/cell data arrays and writes one `.vtu`
//! file; the solvers can reuse it for time series of node displacements and rotations or facet
//! fields, and list the files with [`write_pvd`]. Ready-made writers: [`write_particles`]
//! (points with their diameter), [`write_tets`] and [`write_facets`] (triangles with area,
//! projected area and the node pair they join, plus caller-supplied per-facet fields).
//!
//! Three encodings ([`VtuEncoding`]), all read by ParaView (VTK's `vtkXMLUnstructuredGridReader`):
//!
//! * [`VtuEncoding::Ascii`]: `format="ascii"` arrays, reals with the shortest round-trip
//!   representation ([`super::fmt_real`]); human-readable, the largest files.
//!   [`VtuWriter::write`] and [`VtuWriter::write_to`] write this.
//! * [`VtuEncoding::Binary`]: `format="appended"` arrays in one `<AppendedData
//!   encoding="raw">` block, little-endian, each array preceded by its byte count (UInt64).
//! * [`VtuEncoding::Compressed`] (the default): the same with
//!   `compressor="vtkZLibDataCompressor"`: each array cut into blocks of [`VTU_BLOCK_SIZE`]
//!   bytes, each block zlib-compressed at the fixed level [`VTU_COMPRESSION_LEVEL`], behind
//!   VTK's header of UInt64 `[number of blocks, block size, size of the last block if partial
//!   (0 if full), compressed size of each block]`.
//!
//! Every encoding is deterministic: the same grid gives the same bytes (no timestamps; the
//! pure-Rust zlib of `flate2`/`miniz_oxide` at a fixed level; blocks compressed in parallel
//! are joined in order). Binary values are bit-identical to the grid's `f64`/`i64`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

use super::fmt_real;
use crate::error::{Error, Result};
use crate::geometry::facet::Facet;
use crate::math::Vec3;
use crate::nodes::NodeSet;

/// How a `.vtu` file stores its arrays (see the [module documentation](self)).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum VtuEncoding {
    /// `format="ascii"`: text, shortest round-trip reals (human-readable, largest).
    Ascii,
    /// `format="appended"`, raw little-endian binary, uncompressed.
    Binary,
    /// `format="appended"`, raw binary in zlib-compressed blocks (smallest; the default).
    #[default]
    Compressed,
}

impl VtuEncoding {
    /// The name used in case files: `ascii`, `binary` or `compressed`.
    pub fn name(self) -> &'static str {
        match self {
            VtuEncoding::Ascii => "ascii",
            VtuEncoding::Binary => "binary",
            VtuEncoding::Compressed => "compressed",
        }
    }
}

impl std::fmt::Display for VtuEncoding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Uncompressed bytes per zlib block of [`VtuEncoding::Compressed`] (1 MiB; VTK's own writer
/// uses 32 KiB, its reader takes any size, and larger blocks restart the compressor's
/// dictionary less often: 2.5 % smaller facet frames).
pub const VTU_BLOCK_SIZE: usize = 1 << 20;

/// zlib level of [`VtuEncoding::Compressed`] (fixed, so that the bytes are reproducible).
pub const VTU_COMPRESSION_LEVEL: u32 = 6;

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
        if !ids.len().is_multiple_of(cell_type.n_points()) {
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

    /// The XML declaration and the opening `VTKFile` (with `extra` attributes), `UnstructuredGrid`
    /// and `Piece` tags.
    fn write_head(&self, w: &mut impl Write, extra: &str) -> std::io::Result<()> {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"{extra}>"
        )?;
        writeln!(w, "  <UnstructuredGrid>")?;
        writeln!(
            w,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.n_cells()
        )
    }

    /// Writes the grid as ASCII XML ([`VtuEncoding::Ascii`]) to any writer.
    pub fn write_to(&self, w: &mut impl Write) -> std::io::Result<()> {
        self.check_names()?;
        self.write_head(w, "")?;
        writeln!(w, "      <Points>")?;
        write_array(w, "Float64", "Points", 3, |w| {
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
                    Values::F64(v) => write_array(w, "Float64", &a.name, a.components, |w| {
                        for x in v {
                            write!(w, " {}", fmt_real(*x))?;
                        }
                        Ok(())
                    })?,
                    Values::I64(v) => write_array(w, "Int64", &a.name, a.components, |w| {
                        for x in v {
                            write!(w, " {x}")?;
                        }
                        Ok(())
                    })?,
                }
            }
            writeln!(w, "      </{tag}>")?;
        }
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </UnstructuredGrid>")?;
        writeln!(w, "</VTKFile>")?;
        Ok(())
    }

    /// Writes the grid as ASCII VTU to `path` (parent directories created).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        self.write_with(path, VtuEncoding::Ascii)
    }

    /// Writes the grid to `path` in `encoding` (parent directories created).
    pub fn write_with(&self, path: impl AsRef<Path>, encoding: VtuEncoding) -> Result<()> {
        let path = path.as_ref();
        write_file(path, |w| self.write_to_with(w, encoding))
    }

    /// Writes the grid as XML in `encoding` to any writer ([`VtuEncoding::Ascii`] is
    /// [`VtuWriter::write_to`]).
    pub fn write_to_with(&self, w: &mut impl Write, encoding: VtuEncoding) -> std::io::Result<()> {
        let compressed = match encoding {
            VtuEncoding::Ascii => return self.write_to(w),
            VtuEncoding::Binary => false,
            VtuEncoding::Compressed => true,
        };
        self.check_names()?;
        // (section, VTK type, name, components, little-endian bytes) in file order.
        let types: Vec<u8> = self.types.clone();
        let (cty, conn) = le_ints(self.connectivity.iter().map(|&x| x as i64));
        let (oty, offs) = le_ints(self.offsets.iter().map(|&x| x as i64));
        let mut arrays: Vec<(&str, &str, &str, usize, Vec<u8>)> = vec![
            ("Points", "Float64", "Points", 3, le_vec3(&self.points)),
            ("Cells", cty, "connectivity", 1, conn),
            ("Cells", oty, "offsets", 1, offs),
            ("Cells", "UInt8", "types", 1, types),
        ];
        for (tag, data) in [
            ("PointData", &self.point_data),
            ("CellData", &self.cell_data),
        ] {
            for a in data {
                let (ty, bytes) = match &a.values {
                    Values::F64(v) => ("Float64", le_f64(v)),
                    Values::I64(v) => le_ints(v.iter().copied()),
                };
                arrays.push((tag, ty, &a.name, a.components, bytes));
            }
        }
        let blocks: Vec<Vec<u8>> = if compressed {
            compress_arrays(&arrays.iter().map(|a| a.4.as_slice()).collect::<Vec<_>>())?
        } else {
            arrays
                .iter()
                .map(|a| {
                    let mut b = Vec::with_capacity(8 + a.4.len());
                    b.extend_from_slice(&(a.4.len() as u64).to_le_bytes());
                    b.extend_from_slice(&a.4);
                    b
                })
                .collect()
        };
        let compressor = if compressed {
            " compressor=\"vtkZLibDataCompressor\""
        } else {
            ""
        };
        self.write_head(w, compressor)?;
        let mut offset = 0usize;
        let mut open: Option<&str> = None;
        for ((tag, ty, name, components, _), block) in arrays.iter().zip(&blocks) {
            if open != Some(*tag) {
                if let Some(t) = open {
                    writeln!(w, "      </{t}>")?;
                }
                writeln!(w, "      <{tag}>")?;
                open = Some(*tag);
            }
            writeln!(
                w,
                "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"appended\" offset=\"{offset}\"/>"
            )?;
            offset += block.len();
        }
        if let Some(t) = open {
            writeln!(w, "      </{t}>")?;
        }
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </UnstructuredGrid>")?;
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        for b in &blocks {
            w.write_all(b)?;
        }
        writeln!(w, "\n  </AppendedData>")?;
        writeln!(w, "</VTKFile>")?;
        Ok(())
    }

    /// Refuses array names that would break the XML.
    fn check_names(&self) -> std::io::Result<()> {
        for a in self.point_data.iter().chain(&self.cell_data) {
            if a.name.contains(['"', '<', '>', '&']) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!("VTU array name {:?} contains XML markup characters", a.name),
                ));
            }
        }
        Ok(())
    }
}

fn le_f64(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Integers as `Int32` when every value fits (ids and offsets of any model below 2³¹
/// entries: half the bytes, and a third smaller compressed), else as `Int64`; the VTK type
/// and the little-endian bytes. Ids are below 2⁶³, so `u64 as i64` is exact.
fn le_ints(v: impl Iterator<Item = i64> + Clone) -> (&'static str, Vec<u8>) {
    if v.clone().all(|x| i32::try_from(x).is_ok()) {
        ("Int32", v.flat_map(|x| (x as i32).to_le_bytes()).collect())
    } else {
        ("Int64", v.flat_map(|x| x.to_le_bytes()).collect())
    }
}

fn le_vec3(v: &[Vec3]) -> Vec<u8> {
    v.iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .flat_map(|x| x.to_le_bytes())
        .collect()
}

/// zlib-compresses one block at [`VTU_COMPRESSION_LEVEL`].
fn deflate(chunk: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut e = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(chunk.len() / 2 + 64),
        flate2::Compression::new(VTU_COMPRESSION_LEVEL),
    );
    e.write_all(chunk)?;
    e.finish()
}

/// The arrays in VTK's zlib block layout: for each, the UInt64 header `[blocks, block size,
/// partial last block size (0 if the last block is full), compressed sizes…]`, then the
/// compressed blocks. The blocks of all arrays are compressed independently (in parallel with
/// the `parallel` feature) and joined in order, so the bytes do not depend on the threads.
fn compress_arrays(raws: &[&[u8]]) -> std::io::Result<Vec<Vec<u8>>> {
    let chunks: Vec<(usize, &[u8])> = raws
        .iter()
        .enumerate()
        .flat_map(|(k, r)| r.chunks(VTU_BLOCK_SIZE).map(move |c| (k, c)))
        .collect();
    #[cfg(feature = "parallel")]
    let compressed: Vec<Vec<u8>> = chunks
        .par_iter()
        .map(|(_, c)| deflate(c))
        .collect::<std::io::Result<_>>()?;
    #[cfg(not(feature = "parallel"))]
    let compressed: Vec<Vec<u8>> = chunks
        .iter()
        .map(|(_, c)| deflate(c))
        .collect::<std::io::Result<_>>()?;
    let mut out = Vec::with_capacity(raws.len());
    let mut next = 0;
    for (k, raw) in raws.iter().enumerate() {
        let first = next;
        while next < chunks.len() && chunks[next].0 == k {
            next += 1;
        }
        let blocks = &compressed[first..next];
        let mut b =
            Vec::with_capacity(8 * (3 + blocks.len()) + blocks.iter().map(Vec::len).sum::<usize>());
        let header = [
            blocks.len() as u64,
            VTU_BLOCK_SIZE as u64,
            (raw.len() % VTU_BLOCK_SIZE) as u64,
        ];
        for h in header
            .into_iter()
            .chain(blocks.iter().map(|c| c.len() as u64))
        {
            b.extend_from_slice(&h.to_le_bytes());
        }
        for c in blocks {
            b.extend_from_slice(c);
        }
        out.push(b);
    }
    Ok(out)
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
    write_array(w, ty, name, components, |w| {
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

/// Reads the `(time, file)` entries of a PVD collection written by [`write_pvd`], in order
/// (the times round-trip exactly). A file without a `<Collection>` or with an entry lacking
/// its `timestep` or `file` is an error naming the line.
pub fn read_pvd(path: impl AsRef<Path>) -> Result<Vec<(f64, String)>> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    if !text.contains("<Collection>") {
        return Err(Error::parse(
            path,
            1,
            "not a PVD collection (no <Collection>)",
        ));
    }
    let attr = |line: &str, key: &str| -> Option<String> {
        let start = line.find(&format!(" {key}=\""))? + key.len() + 3;
        let len = line[start..].find('"')?;
        Some(line[start..start + len].to_string())
    };
    let mut entries = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if !line.trim_start().starts_with("<DataSet") {
            continue;
        }
        let bad = || Error::parse(path, i + 1, "a DataSet needs a numeric timestep and a file");
        let t: f64 = attr(line, "timestep")
            .and_then(|t| t.parse().ok())
            .ok_or_else(bad)?;
        let f = attr(line, "file").ok_or_else(bad)?;
        entries.push((t, f));
    }
    Ok(entries)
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

/// Writes [`particles_grid`] to `path` (ASCII).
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

/// Writes [`tets_grid`] to `path` (ASCII).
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
    facets_grid_with(facets, fields, false)
}

/// [`facets_grid`] with shared vertices: each distinct vertex (bit-identical coordinates) is
/// one point, which the triangles of all facets meeting there refer to. The cells, their order
/// and all cell data are those of [`facets_grid`] and ParaView draws the same picture, with
/// about 6.7 times fewer points on generated specimens (a facet's three vertices, the tet's
/// centroid, a face centroid and an edge midpoint, are shared with its neighbours'). The
/// compact form of the binary frames of [`crate::solver::VtuSeries`].
pub fn facets_grid_shared(
    facets: &[Facet],
    fields: &[(&str, FacetField<'_>)],
) -> Result<VtuWriter> {
    facets_grid_with(facets, fields, true)
}

/// The triangles of [`facets_grid_shared`] (the same points and cells) with the caller's
/// `fields` only, without the unchanging cell data (`area`, `projected_area`, `nodes`, `tet`,
/// `normal`): the later frames of a [`crate::solver::VtuSeries`], whose first frame carries
/// that data once.
pub fn facets_grid_shared_bare(
    facets: &[Facet],
    fields: &[(&str, FacetField<'_>)],
) -> Result<VtuWriter> {
    let mut g = facets_mesh(facets, true)?;
    add_fields(&mut g, fields)?;
    Ok(g)
}

fn facets_grid_with(
    facets: &[Facet],
    fields: &[(&str, FacetField<'_>)],
    shared: bool,
) -> Result<VtuWriter> {
    let mut g = facets_mesh(facets, shared)?;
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
    add_fields(&mut g, fields)?;
    Ok(g)
}

/// Adds the caller's per-facet `fields` as cell data.
fn add_fields(g: &mut VtuWriter, fields: &[(&str, FacetField<'_>)]) -> Result<()> {
    for (name, field) in fields {
        match field {
            FacetField::Scalar(v) => g.cell_scalars(name, v)?,
            FacetField::Vector(v) => g.cell_vectors(name, v)?,
        }
    }
    Ok(())
}

/// The facets as triangles (shared or own vertices), without cell data.
fn facets_mesh(facets: &[Facet], shared: bool) -> Result<VtuWriter> {
    if 3 * facets.len() > u32::MAX as usize {
        return Err(Error::Invalid(format!(
            "too many facets ({}) for VTU ids",
            facets.len()
        )));
    }
    Ok(if shared {
        // Points in the order of their first use; lookups only, so the order is deterministic.
        let mut index: std::collections::HashMap<[u64; 3], u32> = std::collections::HashMap::new();
        let mut pts = Vec::new();
        let mut ids = Vec::with_capacity(3 * facets.len());
        for v in facets.iter().flat_map(|f| f.vertices) {
            let key = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
            let id = *index.entry(key).or_insert_with(|| {
                pts.push(v);
                (pts.len() - 1) as u32
            });
            ids.push(id);
        }
        let mut g = VtuWriter::new(pts);
        g.add_cells(CellType::Triangle, &ids)?;
        g
    } else {
        let pts: Vec<Vec3> = facets.iter().flat_map(|f| f.vertices).collect();
        let mut g = VtuWriter::new(pts);
        let ids: Vec<u32> = (0..3 * facets.len() as u32).collect();
        g.add_cells(CellType::Triangle, &ids)?;
        g
    })
}

/// Writes [`facets_grid`] to `path` (ASCII).
pub fn write_facets(
    path: impl AsRef<Path>,
    facets: &[Facet],
    fields: &[(&str, FacetField<'_>)],
) -> Result<()> {
    facets_grid(facets, fields)?.write(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pvd_entries_read_back_exactly() {
        let dir = std::env::temp_dir().join(format!("ldpm-pvd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("frames.pvd");
        let e = vec![
            (0.0, "frame-00000.vtu".to_string()),
            (1.0 / 3.0 * 1e-3, "facets-00000.vtu".to_string()),
            (2.5e-7, "frame-00001.vtu".to_string()),
        ];
        write_pvd(&p, &e).unwrap();
        assert_eq!(read_pvd(&p).unwrap(), e);
        std::fs::write(&p, "<Collection>\n<DataSet file=\"a.vtu\"/>\n").unwrap();
        let err = read_pvd(&p).unwrap_err().to_string();
        assert!(err.contains(":2"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
    use crate::geometry::facet::FacetNormal;
    use crate::geometry::tessellation::tessellate;

    /// A minimal XML reader for the writer's own output: checks that tags nest and close, and
    /// returns (tag name, attributes, text content) of every element in document order.
    type Element = (String, Vec<(String, String)>, String);

    fn parse(xml: &str) -> Vec<Element> {
        let mut out: Vec<Element> = Vec::new();
        let mut stack: Vec<(String, usize)> = Vec::new();
        let mut rest = xml;
        while let Some(start) = rest.find('<') {
            let text = &rest[..start];
            if let Some((_, idx)) = stack.last() {
                out[*idx].2.push_str(text);
            } else {
                assert!(text.trim().is_empty(), "text outside the root: {text:?}");
            }
            let end = rest[start..].find('>').expect("unclosed tag") + start;
            let tag = &rest[start + 1..end];
            rest = &rest[end + 1..];
            if tag.starts_with('?') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                let (open, _) = stack.pop().expect("closing tag without opening");
                assert_eq!(open, name.trim(), "mismatched closing tag");
                continue;
            }
            let self_closing = tag.ends_with('/');
            let tag = tag.trim_end_matches('/');
            let mut parts = tag.splitn(2, char::is_whitespace);
            let name = parts.next().unwrap().to_string();
            let mut attrs = Vec::new();
            let mut a = parts.next().unwrap_or("").trim();
            while !a.is_empty() {
                let eq = a.find("=\"").expect("attribute without value");
                let key = a[..eq].trim().to_string();
                let close = a[eq + 2..].find('"').expect("unterminated attribute") + eq + 2;
                attrs.push((key, a[eq + 2..close].to_string()));
                a = a[close + 1..].trim();
            }
            out.push((name.clone(), attrs, String::new()));
            if !self_closing {
                stack.push((name, out.len() - 1));
            }
        }
        assert!(stack.is_empty(), "unclosed elements {stack:?}");
        assert!(rest.trim().is_empty());
        out
    }

    fn attr<'a>(e: &'a Element, k: &str) -> &'a str {
        &e.1.iter().find(|(key, _)| key == k).unwrap().1
    }

    /// Checks counts: every DataArray has components × (points or cells) values.
    fn check_grid(xml: &str, n_points: usize, n_cells: usize) -> Vec<String> {
        let el = parse(xml);
        assert_eq!(el[0].0, "VTKFile");
        assert_eq!(attr(&el[0], "type"), "UnstructuredGrid");
        let piece = el.iter().find(|e| e.0 == "Piece").unwrap();
        assert_eq!(attr(piece, "NumberOfPoints"), n_points.to_string());
        assert_eq!(attr(piece, "NumberOfCells"), n_cells.to_string());
        let mut section = "";
        let mut names = Vec::new();
        let mut connectivity = 0;
        for e in &el {
            match e.0.as_str() {
                "Points" | "Cells" | "PointData" | "CellData" => section = &e.0,
                "DataArray" => {
                    let comps: usize = attr(e, "NumberOfComponents").parse().unwrap();
                    let n =
                        e.2.split_whitespace()
                            .inspect(|t| {
                                assert!(t.parse::<f64>().is_ok(), "bad value {t}");
                            })
                            .count();
                    let name = attr(e, "Name").to_string();
                    match (section, name.as_str()) {
                        ("Points", _) => assert_eq!(n, 3 * n_points),
                        ("Cells", "connectivity") => connectivity = n,
                        ("Cells", _) => assert_eq!(n, n_cells, "{name}"),
                        ("PointData", _) => assert_eq!(n, comps * n_points, "{name}"),
                        ("CellData", _) => assert_eq!(n, comps * n_cells, "{name}"),
                        _ => panic!("DataArray outside a section"),
                    }
                    names.push(name);
                }
                _ => {}
            }
        }
        // The last offset is the connectivity length.
        let offsets = el
            .iter()
            .find(|e| e.0 == "DataArray" && attr(e, "Name") == "offsets")
            .unwrap();
        let last: usize = offsets
            .2
            .split_whitespace()
            .last()
            .map_or(0, |t| t.parse().unwrap());
        assert_eq!(last, connectivity);
        names
    }

    fn nodes() -> NodeSet {
        NodeSet {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(10.0, 0.0, 0.0),
                Vec3::new(0.0, 10.0, 0.0),
                Vec3::new(0.0, 0.0, 10.0),
                Vec3::new(8.0, 8.0, 8.0),
            ],
            diameters: vec![0.0, 3.0, 2.5, 4.0, 3.5],
            n_surface: 1,
            d0: 2.0,
        }
    }

    fn xml(g: &VtuWriter) -> String {
        let mut buf = Vec::new();
        g.write_to(&mut buf).unwrap();
        String::from_utf8(buf).unwrap()
    }

    #[test]
    fn particles_tets_and_facets_are_well_formed() {
        let n = nodes();
        let names = check_grid(&xml(&particles_grid(&n).unwrap()), 5, 5);
        assert!(names.contains(&"diameter".to_string()));
        let tets = vec![[0, 1, 2, 3], [1, 2, 3, 4]];
        check_grid(&xml(&tets_grid(&n.positions, &tets).unwrap()), 5, 2);
        let facets = tessellate(&n, &tets, FacetNormal::Projected).unwrap();
        let crack: Vec<f64> = (0..facets.len()).map(|i| i as f64 * 0.5).collect();
        let jump: Vec<Vec3> = facets.iter().map(|f| f.n * 1e-3).collect();
        let g = facets_grid(
            &facets,
            &[
                ("crack_opening", FacetField::Scalar(&crack)),
                ("jump", FacetField::Vector(&jump)),
            ],
        )
        .unwrap();
        let names = check_grid(&xml(&g), 72, 24);
        for want in ["area", "projected_area", "nodes", "crack_opening", "jump"] {
            assert!(names.iter().any(|n| n == want), "{want} missing");
        }
        // A field of the wrong length is rejected.
        assert!(facets_grid(&facets, &[("bad", FacetField::Scalar(&crack[1..]))]).is_err());
    }

    #[test]
    fn generic_writer_time_series_and_pvd() {
        let n = nodes();
        let dir = std::env::temp_dir().join(format!("ldpm-vtu-{}", std::process::id()));
        let mut entries = Vec::new();
        for step in 0..3 {
            let mut g = VtuWriter::new(n.positions.clone());
            g.add_cells(CellType::Vertex, &[0, 1, 2, 3, 4]).unwrap();
            let u: Vec<Vec3> = n
                .positions
                .iter()
                .map(|p| p * (1e-3 * step as f64))
                .collect();
            g.point_vectors("displacement", &u).unwrap();
            g.point_vectors("rotation", &[Vec3::zeros(); 5]).unwrap();
            assert!(g.point_scalars("short", &[1.0]).is_err());
            assert!(g.add_cell(CellType::Line, &[0, 9]).is_err());
            let name = format!("step{step}.vtu");
            g.write(dir.join(&name)).unwrap();
            let text = std::fs::read_to_string(dir.join(&name)).unwrap();
            check_grid(&text, 5, 5);
            entries.push((step as f64 * 1e-4, name));
        }
        write_pvd(dir.join("series.pvd"), &entries).unwrap();
        let el = parse(&std::fs::read_to_string(dir.join("series.pvd")).unwrap());
        let sets: Vec<_> = el.iter().filter(|e| e.0 == "DataSet").collect();
        assert_eq!(sets.len(), 3);
        assert_eq!(attr(sets[2], "file"), "step2.vtu");
        assert_eq!(attr(sets[1], "timestep").parse::<f64>().unwrap(), 1e-4);
        assert!(write_pvd(dir.join("bad.pvd"), &[(f64::NAN, "a".into())]).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
