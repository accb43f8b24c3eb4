//! Chrono Workbench (chrono-preprocessor) files, read and written in their own layout.
//!
//! A Workbench mesostructure `<prefix>` is a set of whitespace-separated text files; comment
//! lines start with `//` (banner headers) or `#` (particle file), all ids are zero-based:
//!
//! | file | one row per | columns |
//! |---|---|---|
//! | `<prefix>-data-nodes.dat` | node | `x y z` (mm) |
//! | `<prefix>-data-particles.dat` | node | `n x y z d` (d = 0 for surface nodes; header `# Number of Nodes: N`, `# Number of Aggregates: M`) |
//! | `<prefix>-data-tets.dat` | tet | `n0 n1 n2 n3` (node ids) |
//! | `<prefix>-data-facets.dat` | facet | `Tet IDx IDy IDz Vol pArea cx cy cz px py pz qx qy qz sx sy sz mF` |
//! | `<prefix>-data-facetsVertices.dat` | facet vertex | `x y z` (mm) |
//!
//! Facet rows come tet by tet, 12 per tet in the order of §3.3 ([`FACET_EDGES`]). In a facet
//! row, `IDx IDy IDz` are rows of the facet-vertex file (`3k, 3k+1, 3k+2` for facet `k`), listed
//! in the construction order `[T, F, E]` (tet point, face point, edge point) whatever the facet's
//! orientation; `Vol` is the **unsigned** sum `|v_I| + |v_J|` of the two sub-volumes (mm³),
//! `pArea` the projected area A* (mm²), `c` the centroid of the actual triangle, `p` the unit
//! normal = edge direction `(x_J − x_I)/ℓ`, `q, s` the tangents (`s = p × q`; the Workbench draws
//! `q` at random) and `mF` an integer material flag (0).
//!
//! Numbers are written with Rust's shortest round-trip representation ([`super::fmt_real`]), so
//! write → read gives back the same `f64`. Malformed files give [`Error::Parse`] with the file
//! and the 1-based line.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::fmt_real;
use crate::error::{Error, Result};
use crate::geometry::facet::{Facet, FacetNormal, FACET_EDGES};
use crate::geometry::tessellation::{
    checked_tet, facet_from_triangle, tangents, tessellate, tet_signed_volume,
};
use crate::math::Vec3;
use crate::nodes::NodeSet;

/// Path of the Workbench file `<dir>/<prefix>-data-<kind>.dat` (`kind` = `nodes`, `particles`,
/// `tets`, `facets` or `facetsVertices`).
pub fn file_path(dir: impl AsRef<Path>, prefix: &str, kind: &str) -> PathBuf {
    dir.as_ref().join(format!("{prefix}-data-{kind}.dat"))
}

// ------------------------------------------------------------------------------ reading helpers

/// Data lines of a file: `(1-based line number, tokens)`, comments and blank lines skipped.
fn data_lines(path: &Path) -> Result<Vec<(usize, Vec<String>)>> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut out = Vec::new();
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => Error::parse(path, i + 1, "not valid UTF-8 text"),
            _ => Error::io(path, e),
        })?;
        let t = line.trim();
        if t.is_empty() || t.starts_with("//") || t.starts_with('#') {
            continue;
        }
        out.push((i + 1, t.split_whitespace().map(str::to_string).collect()));
    }
    Ok(out)
}

fn expect_columns(
    path: &Path,
    line: usize,
    tokens: &[String],
    n: usize,
    layout: &str,
) -> Result<()> {
    if tokens.len() != n {
        return Err(Error::parse(
            path,
            line,
            format!("expected {n} columns ({layout}), found {}", tokens.len()),
        ));
    }
    Ok(())
}

fn real(path: &Path, line: usize, tok: &str, what: &str) -> Result<f64> {
    match tok.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(Error::parse(
            path,
            line,
            format!("{what}: '{tok}' is not a finite number"),
        )),
    }
}

fn id(path: &Path, line: usize, tok: &str, what: &str) -> Result<u32> {
    tok.parse::<u32>().map_err(|_| {
        Error::parse(
            path,
            line,
            format!("{what}: '{tok}' is not a non-negative integer id"),
        )
    })
}

fn vec3(path: &Path, line: usize, t: &[String], what: &str) -> Result<Vec3> {
    Ok(Vec3::new(
        real(path, line, &t[0], what)?,
        real(path, line, &t[1], what)?,
        real(path, line, &t[2], what)?,
    ))
}

fn create(path: &Path) -> Result<BufWriter<File>> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
    }
    Ok(BufWriter::new(
        File::create(path).map_err(|e| Error::io(path, e))?,
    ))
}

const BANNER: &str =
    "// ================================================================================";

/// The Workbench banner header: title, data structure line and optional note lines.
fn banner(title: &str, structure: &str, notes: &[&str]) -> String {
    let mut s = String::new();
    s.push_str(BANNER);
    s.push('\n');
    s.push_str(&format!(
        "// Written by ldpm {} in the CHRONO WORKBENCH layout\n",
        env!("CARGO_PKG_VERSION")
    ));
    s.push_str("// (github.com/Concrete-Chrono-Development/chrono-preprocessor)\n");
    s.push_str(BANNER);
    s.push('\n');
    s.push_str(&format!("// {title}\n"));
    s.push_str(BANNER);
    s.push_str("\n//\n// Data Structure:\n");
    s.push_str(&format!("// {structure}\n"));
    for n in notes {
        s.push_str(&format!("// {n}\n"));
    }
    s.push_str("//\n");
    s.push_str(BANNER);
    s.push('\n');
    s
}

fn finish(path: &Path, w: BufWriter<File>) -> Result<()> {
    w.into_inner()
        .map_err(|e| Error::io(path, e.into_error()))?
        .sync_all()
        .map_err(|e| Error::io(path, e))
}

macro_rules! wr {
    ($path:expr, $w:expr, $($arg:tt)*) => {
        write!($w, $($arg)*).map_err(|e| Error::io($path, e))?
    };
}

// ------------------------------------------------------------------------------ points (x y z)

fn read_points(path: &Path) -> Result<Vec<Vec3>> {
    data_lines(path)?
        .into_iter()
        .map(|(line, t)| {
            expect_columns(path, line, &t, 3, "x y z")?;
            vec3(path, line, &t, "coordinate")
        })
        .collect()
}

fn write_point_row(path: &Path, w: &mut impl Write, p: &Vec3) -> Result<()> {
    wr!(
        path,
        w,
        "{} {} {}\n",
        fmt_real(p.x),
        fmt_real(p.y),
        fmt_real(p.z)
    );
    Ok(())
}

const FACET_VERTEX_TITLE: &str = "Facet Vertex Data File";

fn write_points(path: &Path, title: &str, points: &[Vec3]) -> Result<()> {
    let mut w = create(path)?;
    wr!(path, w, "{}", banner(title, "X Y Z", &[]));
    for p in points {
        write_point_row(path, &mut w, p)?;
    }
    finish(path, w)
}

/// Reads a `-data-nodes.dat` file (`x y z` per node, mm).
pub fn read_nodes(path: impl AsRef<Path>) -> Result<Vec<Vec3>> {
    read_points(path.as_ref())
}

/// Writes a `-data-nodes.dat` file (`x y z` per node, mm).
pub fn write_nodes(path: impl AsRef<Path>, positions: &[Vec3]) -> Result<()> {
    write_points(path.as_ref(), "Node Data File", positions)
}

/// Reads a `-data-facetsVertices.dat` file (`x y z` per facet vertex, mm).
pub fn read_facet_vertices(path: impl AsRef<Path>) -> Result<Vec<Vec3>> {
    read_points(path.as_ref())
}

/// Writes a `-data-facetsVertices.dat` file (`x y z` per facet vertex, mm).
pub fn write_facet_vertices(path: impl AsRef<Path>, vertices: &[Vec3]) -> Result<()> {
    write_points(path.as_ref(), FACET_VERTEX_TITLE, vertices)
}

// ------------------------------------------------------------------------------ particles

/// Contents of a `-data-particles.dat` file: every node with its diameter (0 for surface
/// nodes), in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleTable {
    /// Node positions, mm.
    pub positions: Vec<Vec3>,
    /// Diameters, mm (0 for surface nodes).
    pub diameters: Vec<f64>,
}

impl ParticleTable {
    /// The node set with nominal minimum particle size `d0` (mm), which the Workbench files do
    /// not store. Surface nodes (d = 0) must come first, as the Workbench writes them.
    pub fn into_node_set(self, d0: f64) -> Result<NodeSet> {
        crate::error::check_positive("d0", d0)?;
        let n_surface = self.diameters.iter().take_while(|&&d| d == 0.0).count();
        if let Some(i) = self.diameters[n_surface..].iter().position(|&d| d == 0.0) {
            return Err(Error::Invalid(format!(
                "node {} has d = 0 after the first particle: surface nodes must come first",
                n_surface + i
            )));
        }
        Ok(NodeSet {
            positions: self.positions,
            diameters: self.diameters,
            n_surface,
            d0,
        })
    }
}

/// Parses the count in a `# Number of <what>: N` header line.
fn header_count(line: &str, what: &str) -> Option<Option<usize>> {
    let rest = line.trim_start_matches('#').trim();
    let rest = rest.strip_prefix(&format!("Number of {what}:"))?;
    Some(rest.trim().parse::<usize>().ok())
}

/// Reads a `-data-particles.dat` file: rows `n x y z d` with `n` = 0, 1, 2, ... and `d ≥ 0`
/// (mm). The `# Number of Nodes:` and `# Number of Aggregates:` header counts, when present,
/// are checked against the rows.
pub fn read_particles(path: impl AsRef<Path>) -> Result<ParticleTable> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut table = ParticleTable::default();
    let (mut n_nodes, mut n_aggr) = (None, None);
    for (i, line) in BufReader::new(file).lines().enumerate() {
        let line_no = i + 1;
        let line = line.map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => Error::parse(path, line_no, "not valid UTF-8 text"),
            _ => Error::io(path, e),
        })?;
        let t = line.trim();
        if t.starts_with('#') || t.starts_with("//") {
            for (what, slot) in [("Nodes", &mut n_nodes), ("Aggregates", &mut n_aggr)] {
                match header_count(t, what) {
                    Some(Some(n)) => *slot = Some((n, line_no)),
                    Some(None) => {
                        return Err(Error::parse(
                            path,
                            line_no,
                            format!("bad 'Number of {what}' count"),
                        ))
                    }
                    None => {}
                }
            }
            continue;
        }
        if t.is_empty() {
            continue;
        }
        let tok: Vec<&str> = t.split_whitespace().collect();
        if tok.len() != 5 {
            return Err(Error::parse(
                path,
                line_no,
                format!("expected 5 columns (n x y z d), found {}", tok.len()),
            ));
        }
        let n = id(path, line_no, tok[0], "node number")? as usize;
        if n != table.positions.len() {
            return Err(Error::parse(
                path,
                line_no,
                format!(
                    "node number {n} out of sequence (expected {})",
                    table.positions.len()
                ),
            ));
        }
        let p = Vec3::new(
            real(path, line_no, tok[1], "x")?,
            real(path, line_no, tok[2], "y")?,
            real(path, line_no, tok[3], "z")?,
        );
        let d = real(path, line_no, tok[4], "diameter")?;
        if d < 0.0 {
            return Err(Error::parse(
                path,
                line_no,
                format!("negative diameter {d}"),
            ));
        }
        table.positions.push(p);
        table.diameters.push(d);
    }
    let n_particles = table.diameters.iter().filter(|&&d| d > 0.0).count();
    if let Some((n, line)) = n_nodes {
        if n != table.positions.len() {
            return Err(Error::parse(
                path,
                line,
                format!(
                    "header says {n} nodes, the file has {}",
                    table.positions.len()
                ),
            ));
        }
    }
    if let Some((n, line)) = n_aggr {
        if n != n_particles {
            return Err(Error::parse(
                path,
                line,
                format!("header says {n} aggregates, the file has {n_particles} (d > 0)"),
            ));
        }
    }
    Ok(table)
}

/// Writes a `-data-particles.dat` file: every node as `n x y z d` (surface nodes with d = 0),
/// with the Workbench comment header and counts.
pub fn write_particles(path: impl AsRef<Path>, nodes: &NodeSet) -> Result<()> {
    let path = path.as_ref();
    if nodes.diameters.len() != nodes.positions.len() {
        return Err(Error::Invalid(format!(
            "node set has {} positions but {} diameters",
            nodes.positions.len(),
            nodes.diameters.len()
        )));
    }
    let mut w = create(path)?;
    let d = |i: usize| {
        if i < nodes.n_surface {
            0.0
        } else {
            nodes.diameters[i]
        }
    };
    let n_aggr = (0..nodes.len()).filter(|&i| d(i) > 0.0).count();
    wr!(
        path,
        w,
        "# Particle Data Generated with ldpm {}\n# [n x y z d]\n# Note: Node numbers are zero-indexed\n\n# Number of Nodes: {}\n# Number of Aggregates: {}\n",
        env!("CARGO_PKG_VERSION"),
        nodes.len(),
        n_aggr
    );
    for (i, p) in nodes.positions.iter().enumerate() {
        wr!(
            path,
            w,
            "{i} {} {} {} {}\n",
            fmt_real(p.x),
            fmt_real(p.y),
            fmt_real(p.z),
            fmt_real(d(i))
        );
    }
    wr!(path, w, "\n");
    finish(path, w)
}

// ------------------------------------------------------------------------------ tets

/// Reads a `-data-tets.dat` file: four zero-based node ids per row.
pub fn read_tets(path: impl AsRef<Path>) -> Result<Vec<[u32; 4]>> {
    let path = path.as_ref();
    data_lines(path)?
        .into_iter()
        .map(|(line, t)| {
            expect_columns(path, line, &t, 4, "four node ids")?;
            let mut tet = [0u32; 4];
            for k in 0..4 {
                tet[k] = id(path, line, &t[k], "node id")?;
            }
            Ok(tet)
        })
        .collect()
}

/// Writes a `-data-tets.dat` file.
pub fn write_tets(path: impl AsRef<Path>, tets: &[[u32; 4]]) -> Result<()> {
    let path = path.as_ref();
    let mut w = create(path)?;
    wr!(
        path,
        w,
        "{}",
        banner(
            "Tetrahedra Data File",
            "Node 1 Node 2 Node 3 Node 4",
            &["Note: Node numbers are zero-indexed"]
        )
    );
    for t in tets {
        wr!(path, w, "{} {} {} {}\n", t[0], t[1], t[2], t[3]);
    }
    finish(path, w)
}

// ------------------------------------------------------------------------------ validation

/// Checks an imported mesh (`tets` over `nodes`, read from `tets_path`) the way generated ones
/// are built: at least one tet; ids in range and distinct within a tet; no tet listed twice;
/// no flat tet; every face shared by at most two tets, consistently (no overlapping or
/// tangled tets, checked on the tets oriented positively, see
/// [`crate::geometry::validate::topology_report`]); every node in some tet; no cavity or
/// separate piece (Euler characteristic `V − E + F − T` ≤ 1, missing interior tets raise it);
/// and a `d0` (mm) no larger than the smallest particle of the file. Errors name the tets
/// (zero-based, as in the file) or nodes.
///
/// Missing tets at the surface and a wrong overall volume are only seen against the declared
/// shape (`ldpm run` compares Σ|V_tet| with it).
pub fn validate_mesh(tets_path: &Path, nodes: &NodeSet, tets: &[[u32; 4]]) -> Result<()> {
    use crate::geometry::validate::topology_report;
    let file = tets_path.display();
    if tets.is_empty() {
        return Err(Error::Geometry(format!(
            "{file} holds no tets (no rows of four node ids): a mesostructure needs its \
             tetrahedra"
        )));
    }
    let n = nodes.len();
    for (t, tet) in tets.iter().enumerate() {
        if let Some(&id) = tet.iter().find(|&&id| id as usize >= n) {
            return Err(Error::Geometry(format!(
                "{file}: tet {t} {tet:?} refers to node {id}, but the particle file has {n} \
                 nodes (ids are zero-based)"
            )));
        }
        if (0..4).any(|i| (i + 1..4).any(|j| tet[i] == tet[j])) {
            return Err(Error::Geometry(format!(
                "{file}: tet {t} {tet:?} repeats a node"
            )));
        }
    }
    let mut sorted: Vec<([u32; 4], usize)> = tets
        .iter()
        .enumerate()
        .map(|(t, v)| {
            let mut k = *v;
            k.sort_unstable();
            (k, t)
        })
        .collect();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(Error::Geometry(format!(
            "{file}: tets {} and {} are the same tet (nodes {:?}): duplicated tets overlap",
            w[0].1, w[1].1, w[0].0
        )));
    }
    drop(sorted);
    // Positively oriented copies (Workbench files may list either orientation) for topology.
    let mut oriented = Vec::with_capacity(tets.len());
    for (t, tet) in tets.iter().enumerate() {
        let x = checked_tet(&nodes.positions, t, tet)
            .map_err(|e| Error::Geometry(format!("{file}: {e}")))?;
        let mut v = *tet;
        if tet_signed_volume(&x) < 0.0 {
            v.swap(2, 3);
        }
        oriented.push(v);
    }
    let topo = topology_report(n, &oriented, None);
    let tets_with = |f: &[u32; 3]| -> Vec<usize> {
        tets.iter()
            .enumerate()
            .filter(|(_, v)| f.iter().all(|i| v.contains(i)))
            .map(|(t, _)| t)
            .collect()
    };
    if let Some(f) = topo.nonmanifold_faces.first() {
        return Err(Error::Geometry(format!(
            "{file}: tets {:?} share the face {f:?} (more than two tets on one face): the \
             mesh is tangled, its tets overlap",
            tets_with(f)
        )));
    }
    if let Some(f) = topo.inconsistent_faces.first() {
        return Err(Error::Geometry(format!(
            "{file}: tets {:?} lie on the same side of their shared face {f:?}: the mesh is \
             tangled, its tets overlap",
            tets_with(f)
        )));
    }
    let mut used = vec![false; n];
    for v in tets {
        for &i in v {
            used[i as usize] = true;
        }
    }
    if let Some(i) = used.iter().position(|u| !u) {
        let unused = used.iter().filter(|u| !**u).count();
        return Err(Error::Geometry(format!(
            "{file}: node {i} (and {} more) is in no tet: missing tets, or nodes the mesh \
             does not use",
            unused - 1
        )));
    }
    if topo.euler > 1 {
        return Err(Error::Geometry(format!(
            "{file}: the {} tets do not fill one solid (Euler characteristic V − E + F − T = \
             {}, 1 for a solid without cavities): missing tets leave {} hole(s) inside, or the \
             mesh has several pieces",
            tets.len(),
            topo.euler,
            topo.euler - 1
        )));
    }
    if nodes.n_particles() > 0 {
        let d_min = nodes.diameters[nodes.n_surface..]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if nodes.d0 > d_min * (1.0 + 1e-6) {
            return Err(Error::param(
                "d0",
                nodes.d0,
                &format!(
                    "larger than the smallest particle of the mesostructure ({d_min} mm): d0 \
                     is the minimum particle size of the mix that generated it (surface nodes \
                     act as spheres of 1.1·d0)"
                ),
            ));
        }
    }
    Ok(())
}

/// Checks the cell volumes (mm³, one per node) of an imported mesostructure: a node whose cell
/// is empty or negative means the nominal `d0` (mm) does not fit the mesh (surface nodes act as
/// spheres of 1.1·d0 and swallow their neighbours' cells).
pub fn check_cell_volumes(nodes: &NodeSet, volumes: &[f64]) -> Result<()> {
    if let Some((i, v)) = volumes
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        let bad = volumes
            .iter()
            .filter(|v| !(v.is_finite() && **v > 0.0))
            .count();
        return Err(Error::param(
            "d0",
            nodes.d0,
            &format!(
                "the cell of node {i} (and {} more) has volume {v:e} mm³ (must be > 0): with \
                 this d0 the surface nodes act as spheres of 1.1·d0 = {} mm that overlap their \
                 neighbours; give the d0 of the mix that generated the mesostructure",
                bad - 1,
                1.1 * nodes.d0
            ),
        ));
    }
    Ok(())
}

// ------------------------------------------------------------------------------ facets

/// One row of a `-data-facets.dat` file (19 columns).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FacetRow {
    /// `Tet`: the tet containing the facet.
    pub tet: u32,
    /// `IDx IDy IDz`: rows of the facet-vertex file, in the order `[T, F, E]`.
    pub vertices: [u32; 3],
    /// `Vol`: unsigned `|v_I| + |v_J|`, mm³.
    pub volume: f64,
    /// `pArea`: projected area A*, mm².
    pub projected_area: f64,
    /// `cx cy cz`: centroid of the actual triangle, mm.
    pub centroid: Vec3,
    /// `px py pz`: unit normal (edge direction I → J).
    pub n: Vec3,
    /// `qx qy qz`: first tangent.
    pub m: Vec3,
    /// `sx sy sz`: second tangent.
    pub l: Vec3,
    /// `mF`: material flag.
    pub material: i64,
}

const FACET_COLUMNS: &str = "Tet IDx IDy IDz Vol pArea cx cy cz px py pz qx qy qz sx sy sz mF";

/// Reads a `-data-facets.dat` file (19 columns per row).
pub fn read_facets(path: impl AsRef<Path>) -> Result<Vec<FacetRow>> {
    let path = path.as_ref();
    data_lines(path)?
        .into_iter()
        .map(|(line, t)| {
            expect_columns(path, line, &t, 19, FACET_COLUMNS)?;
            let r = |k: usize, what: &str| real(path, line, &t[k], what);
            let v = |k: usize, what: &str| -> Result<Vec3> {
                Ok(Vec3::new(r(k, what)?, r(k + 1, what)?, r(k + 2, what)?))
            };
            let material = t[18].parse::<i64>().map_err(|_| {
                Error::parse(path, line, format!("mF: '{}' is not an integer", t[18]))
            })?;
            Ok(FacetRow {
                tet: id(path, line, &t[0], "Tet")?,
                vertices: [
                    id(path, line, &t[1], "IDx")?,
                    id(path, line, &t[2], "IDy")?,
                    id(path, line, &t[3], "IDz")?,
                ],
                volume: r(4, "Vol")?,
                projected_area: r(5, "pArea")?,
                centroid: v(6, "centroid")?,
                n: v(9, "normal")?,
                m: v(12, "tangent q")?,
                l: v(15, "tangent s")?,
                material,
            })
        })
        .collect()
}

fn facets_banner() -> String {
    banner(
        "Facet Data File",
        FACET_COLUMNS,
        &[
            "One line per facet, ordering is Tet 1 (Facet 1-12),...,Tet N (Facet 1-12)",
            "Note: All indices are zero-indexed",
        ],
    )
}

fn write_facet_row(path: &Path, w: &mut impl Write, f: &FacetRow) -> Result<()> {
    wr!(
        path,
        w,
        "{} {} {} {}",
        f.tet,
        f.vertices[0],
        f.vertices[1],
        f.vertices[2]
    );
    for x in [f.volume, f.projected_area] {
        wr!(path, w, " {}", fmt_real(x));
    }
    for v in [f.centroid, f.n, f.m, f.l] {
        wr!(
            path,
            w,
            " {} {} {}",
            fmt_real(v.x),
            fmt_real(v.y),
            fmt_real(v.z)
        );
    }
    wr!(path, w, " {}\n", f.material);
    Ok(())
}

/// Writes a `-data-facets.dat` file.
pub fn write_facets(path: impl AsRef<Path>, rows: &[FacetRow]) -> Result<()> {
    let path = path.as_ref();
    let mut w = create(path)?;
    wr!(path, w, "{}", facets_banner());
    for f in rows {
        write_facet_row(path, &mut w, f)?;
    }
    finish(path, w)
}

/// Distance from `p` to the line through `a` with unit direction `e`.
fn line_distance(p: &Vec3, a: &Vec3, e: &Vec3) -> f64 {
    (p - a).cross(e).norm()
}

/// The Workbench rows and facet vertices (`3k, 3k+1, 3k+2` for facet `k`) of a list of facets
/// over node positions (mm).
///
/// Vertices are given back in the construction order `[T, F, E]` (the edge point is recognised
/// as the one of the two non-tet-point vertices lying on the edge line). The normal column is
/// always the edge direction and the tangents those of the facet when its normal is the edge
/// direction (else [`tangents`] of the edge direction), so the file has Workbench semantics
/// for facets built with either [`FacetNormal`].
pub fn facet_rows(facets: &[Facet], positions: &[Vec3]) -> Result<(Vec<FacetRow>, Vec<Vec3>)> {
    check_facet_count(facets.len())?;
    let mut rows = Vec::with_capacity(facets.len());
    let mut verts = Vec::with_capacity(3 * facets.len());
    for (k, f) in facets.iter().enumerate() {
        let (row, tfe) = facet_row(k, f, positions)?;
        rows.push(row);
        verts.extend_from_slice(&tfe);
    }
    Ok((rows, verts))
}

fn check_facet_count(n: usize) -> Result<()> {
    if 3 * n > u32::MAX as usize {
        return Err(Error::Invalid(format!("too many facets ({n}) for u32 ids")));
    }
    Ok(())
}

/// The Workbench row of facet `k` and its three vertices in the order `[T, F, E]`.
fn facet_row(k: usize, f: &Facet, positions: &[Vec3]) -> Result<(FacetRow, [Vec3; 3])> {
    let [i, j] = f.nodes.map(|n| n as usize);
    if i >= positions.len() || j >= positions.len() {
        return Err(Error::Geometry(format!(
            "facet {k} joins nodes {:?}, but there are only {} nodes",
            f.nodes,
            positions.len()
        )));
    }
    let (xi, xj) = (positions[i], positions[j]);
    let e = (xj - xi).normalize();
    let v = f.vertices;
    // Stored [T, F, E] (not swapped) or [T, E, F] (swapped); E lies on the edge line.
    let tfe = if line_distance(&v[1], &xi, &e) < line_distance(&v[2], &xi, &e) {
        [v[0], v[2], v[1]]
    } else {
        v
    };
    let (m, l) = if (f.n - e).norm() <= 1e-12 {
        (f.m, f.l)
    } else {
        tangents(&e)
    };
    let row = FacetRow {
        tet: f.tet,
        vertices: [3 * k as u32, 3 * k as u32 + 1, 3 * k as u32 + 2],
        volume: f.sub_volumes[0].abs() + f.sub_volumes[1].abs(),
        projected_area: f.projected_area,
        centroid: f.centroid,
        n: e,
        m,
        l,
        material: 0,
    };
    Ok((row, tfe))
}

/// Writes the `-data-facets.dat` and `-data-facetsVertices.dat` files of `facets` over node
/// positions (mm) in one pass, one row at a time: the same bytes as [`facet_rows`] followed by
/// [`write_facets`] and [`write_facet_vertices`], without holding the rows in memory.
pub fn write_facet_files(
    facets_path: impl AsRef<Path>,
    vertices_path: impl AsRef<Path>,
    facets: &[Facet],
    positions: &[Vec3],
) -> Result<()> {
    let (fp, vp) = (facets_path.as_ref(), vertices_path.as_ref());
    check_facet_count(facets.len())?;
    let mut wf = create(fp)?;
    let mut wv = create(vp)?;
    wr!(fp, wf, "{}", facets_banner());
    wr!(vp, wv, "{}", banner(FACET_VERTEX_TITLE, "X Y Z", &[]));
    for (k, f) in facets.iter().enumerate() {
        let (row, tfe) = facet_row(k, f, positions)?;
        write_facet_row(fp, &mut wf, &row)?;
        for p in &tfe {
            write_point_row(vp, &mut wv, p)?;
        }
    }
    finish(fp, wf)?;
    finish(vp, wv)
}

/// Facets rebuilt from Workbench facet rows and vertices, over the nodes and tets they belong
/// to (rows tet by tet, 12 per tet, as the Workbench writes them).
///
/// Geometry (orientation, areas, signed sub-volumes, centroid) is recomputed from the vertex
/// coordinates exactly as the tessellation does ([`facet_from_triangle`]). With
/// [`FacetNormal::Projected`] the file's tangents are kept when they are orthonormal to the edge
/// direction (to 1e-6), otherwise deterministic ones are used.
pub fn facets_from_rows(
    rows: &[FacetRow],
    vertices: &[Vec3],
    positions: &[Vec3],
    tets: &[[u32; 4]],
    normal: FacetNormal,
) -> Result<Vec<Facet>> {
    if rows.len() != 12 * tets.len() {
        return Err(Error::Invalid(format!(
            "{} facet rows for {} tets (expected 12 per tet)",
            rows.len(),
            tets.len()
        )));
    }
    let mut out = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        let (t, slot) = (k / 12, k % 12);
        if row.tet as usize != t {
            return Err(Error::Invalid(format!(
                "facet row {k} belongs to tet {}, expected tet {t} (12 rows per tet, in order)",
                row.tet
            )));
        }
        let x = checked_tet(positions, t, &tets[t])?;
        let mut p = [Vec3::zeros(); 3];
        for (pc, &vid) in p.iter_mut().zip(&row.vertices) {
            let vid = vid as usize;
            *pc = *vertices.get(vid).ok_or_else(|| {
                Error::Invalid(format!(
                    "facet row {k} uses vertex {vid}, but there are only {} facet vertices",
                    vertices.len()
                ))
            })?;
        }
        let [a, b] = FACET_EDGES[slot];
        let mut f = facet_from_triangle(
            p,
            &x[a],
            &x[b],
            slot,
            tet_signed_volume(&x),
            t as u32,
            [tets[t][a], tets[t][b]],
            normal,
        );
        if normal == FacetNormal::Projected {
            let orthonormal = (row.m.norm() - 1.0).abs() < 1e-6
                && row.m.dot(&f.n).abs() < 1e-6
                && (row.l - f.n.cross(&row.m)).norm() < 1e-6;
            if orthonormal {
                f.m = row.m;
                f.l = row.l;
            }
        }
        out.push(f);
    }
    Ok(out)
}

// ------------------------------------------------------------------------------ whole sets

/// Writes the five Workbench files `<prefix>-data-{nodes,particles,tets,facets,
/// facetsVertices}.dat` into `dir` (created if missing); returns their paths.
pub fn write_all(
    dir: impl AsRef<Path>,
    prefix: &str,
    nodes: &NodeSet,
    tets: &[[u32; 4]],
    facets: &[Facet],
) -> Result<Vec<PathBuf>> {
    let dir = dir.as_ref();
    let paths: Vec<PathBuf> = ["nodes", "particles", "tets", "facets", "facetsVertices"]
        .iter()
        .map(|k| file_path(dir, prefix, k))
        .collect();
    write_nodes(&paths[0], &nodes.positions)?;
    write_particles(&paths[1], nodes)?;
    write_tets(&paths[2], tets)?;
    write_facet_files(&paths[3], &paths[4], facets, &nodes.positions)?;
    Ok(paths)
}

/// What [`retessellate`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct RetessellateReport {
    /// The `-data-facets.dat` file written.
    pub facets_path: PathBuf,
    /// The `-data-facetsVertices.dat` file written.
    pub vertices_path: PathBuf,
    /// Nodes read.
    pub nodes: usize,
    /// Tets read.
    pub tets: usize,
    /// Facets written (12 per tet).
    pub facets: usize,
    /// Σ |V_tet|, mm³.
    pub tet_volume_sum: f64,
    /// Σ of the signed sub-volumes (= Σ cell volumes), mm³.
    pub signed_volume_sum: f64,
    /// Σ of the unsigned `Vol` column written, mm³ (exceeds `tet_volume_sum` where facets fold).
    pub unsigned_volume_sum: f64,
}

/// `ldpm workbench tessellate`: recomputes the facets of an existing Workbench mesostructure
/// from its particle file (`n x y z d`, d = 0 for surface nodes) and tet file (zero-based ids),
/// with nominal minimum particle size `d0` (mm; surface nodes act with `1.1·d0`), and writes
/// `<out_dir>/<prefix>-data-facets.dat` and `<out_dir>/<prefix>-data-facetsVertices.dat` in the
/// Workbench layout and row order (tet by tet, 12 facets each). `out_dir` is created if
/// missing.
pub fn retessellate(
    particles_path: impl AsRef<Path>,
    tets_path: impl AsRef<Path>,
    d0: f64,
    out_dir: impl AsRef<Path>,
    prefix: &str,
) -> Result<RetessellateReport> {
    let tets_path = tets_path.as_ref();
    let nodes = read_particles(particles_path)?.into_node_set(d0)?;
    let tets = read_tets(tets_path)?;
    validate_mesh(tets_path, &nodes, &tets)?;
    let facets = tessellate(&nodes, &tets, FacetNormal::Projected)?;
    let mut cell = vec![0.0; nodes.len()];
    for f in &facets {
        for side in 0..2 {
            cell[f.nodes[side] as usize] += f.sub_volumes[side];
        }
    }
    check_cell_volumes(&nodes, &cell)?;
    let facets_path = file_path(&out_dir, prefix, "facets");
    let vertices_path = file_path(&out_dir, prefix, "facetsVertices");
    write_facet_files(&facets_path, &vertices_path, &facets, &nodes.positions)?;
    let tet_volume_sum = tets
        .iter()
        .map(|t| tet_signed_volume(&t.map(|i| nodes.positions[i as usize])).abs())
        .sum();
    Ok(RetessellateReport {
        facets_path,
        vertices_path,
        nodes: nodes.len(),
        tets: tets.len(),
        facets: facets.len(),
        tet_volume_sum,
        signed_volume_sum: facets
            .iter()
            .map(|f| f.sub_volumes[0] + f.sub_volumes[1])
            .sum(),
        unsigned_volume_sum: facets
            .iter()
            .map(|f| f.sub_volumes[0].abs() + f.sub_volumes[1].abs())
            .sum(),
    })
}
