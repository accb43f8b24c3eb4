//! The single-tetrahedron laboratory: one tet, all 24 DOFs prescribed, the facet law driven
//! through the load cases of the single-tet study (formulation §4, §6, §9.2; issue "single-tet").
//!
//! No equilibrium solve is needed: at every time `t_k = k·dt` (k = 1…n, `n·dt` = the step's time
//! period) the nodal DOFs are read from the case's amplitude tables, the 12 facet strains
//! (§4.2) and the tet volumetric strain (§4.3) are computed, and every facet's law is updated from
//! its committed state.
//!
//! Inputs:
//! - a Chrono Workbench particle file of the tet (`n x y z d` per line, `#` comments; nodes 0–3,
//!   tessellation radius `d/2`), see [`read_particles`];
//! - a load-case deck in Abaqus input syntax (the `cases/*.inp` of the study), see
//!   [`SingleTetCase::parse_inp`]: `*Nset`, `*Amplitude` (tabular, linear interpolation, held
//!   constant after the last point), `*Dynamic`/`*Static` (time period), `*Boundary[,
//!   amplitude=NAME]` lines `node-or-set, first-dof, last-dof[, magnitude]`. Every DOF not named
//!   is fixed. Node labels are 1-based; label `i` is tet node `i − 1`. Displacements in mm,
//!   rotations in rad, time in s.
//!
//! Output ([`SingleTetHistory::write_tsv`]): a tab-separated table with the header `step time`
//! and, for every facet f = 0…11 in Workbench order, `sN_f sT_f eN_f eT_f` (σ_N and
//! |σ_T| = hypot(σ_M, σ_L) in MPa, e_N and |e_T| = hypot(e_M, e_L)); one row per step.
//!
//! [`read_oas_history`] reads the OAS reference histories of the study (`elemental_stress_strain_*`,
//! stresses in Pa) into the same form, and [`compare_histories`] gives the worst differences.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::geometry::facet::{FacetNormal, FACET_EDGES};
use crate::geometry::tessellation::tessellate_tet;
use crate::law::{FacetInfo, FacetLaw, FacetStrain};
use crate::math::{Vec3, Vec6};
use crate::mechanics::kinematics::{facet_strain, tet_volumetric_strain, VolumetricStrain};

/// A piecewise-linear amplitude table `(time s, value)`, times non-decreasing.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Amplitude {
    /// Name as in the deck (lower case).
    pub name: String,
    /// `(time, value)` points.
    pub points: Vec<(f64, f64)>,
}

impl Amplitude {
    /// Linear interpolation at `t` (s); the first/last value is held outside the table.
    pub fn value(&self, t: f64) -> f64 {
        let p = &self.points;
        if p.is_empty() {
            return 0.0;
        }
        if t <= p[0].0 {
            return p[0].1;
        }
        for w in p.windows(2) {
            let ((t0, v0), (t1, v1)) = (w[0], w[1]);
            if t <= t1 {
                if t1 == t0 {
                    return v1;
                }
                return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
            }
        }
        p[p.len() - 1].1
    }
}

/// How one nodal DOF moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum DofDrive {
    /// Held at zero.
    #[default]
    Fixed,
    /// `scale · amplitude(t)` with the amplitude's index in [`SingleTetCase::amplitudes`].
    Amplitude {
        /// Index into [`SingleTetCase::amplitudes`].
        index: usize,
        /// Magnitude multiplying the amplitude (mm or rad).
        scale: f64,
    },
}

/// A parsed single-tet load case: time period, amplitude tables, and the drive of each of the
/// 24 DOFs (`dofs[node][k]`, k = 0..3 translations x, y, z, 3..6 rotations).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SingleTetCase {
    /// Duration of the step, s.
    pub time_period: f64,
    /// Amplitude tables.
    pub amplitudes: Vec<Amplitude>,
    /// Drive of each DOF.
    pub dofs: [[DofDrive; 6]; 4],
    /// Node coordinates listed in the deck's `*Node` block (label − 1 → position), mm.
    pub nodes: Vec<Option<Vec3>>,
}

fn numbers(line: &str, path: &Path, lno: usize) -> Result<Vec<f64>> {
    line.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(Error::parse(
                path,
                lno,
                format!("expected a finite number, found {s:?}"),
            )),
            Err(_) => Err(Error::parse(
                path,
                lno,
                format!("expected a number, found {s:?}"),
            )),
        })
        .collect()
}

fn option<'a>(keyword_line: &'a str, key: &str) -> Option<&'a str> {
    keyword_line.split(',').skip(1).find_map(|kv| {
        let mut it = kv.splitn(2, '=');
        let k = it.next()?.trim();
        let v = it.next()?.trim();
        k.eq_ignore_ascii_case(key).then_some(v)
    })
}

impl SingleTetCase {
    /// Reads and parses a deck file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse_inp(&text, path)
    }

    /// Parses a deck (`path` is used in error messages only).
    pub fn parse_inp(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path: PathBuf = path.as_ref().to_path_buf();
        #[derive(PartialEq)]
        enum Block {
            None,
            Node,
            Nset(String),
            Amplitude(usize),
            Step,
            Boundary(Option<usize>),
        }
        let mut block = Block::None;
        let mut nsets: Vec<(String, Vec<usize>)> = Vec::new();
        let mut amplitudes: Vec<Amplitude> = Vec::new();
        let mut pending_amp_names: Vec<(String, usize)> = Vec::new();
        let mut time_period = None;
        let mut dofs = [[DofDrive::Fixed; 6]; 4];
        let mut nodes: Vec<Option<Vec3>> = Vec::new();
        // boundary lines are resolved after all nsets/amplitudes are known
        let mut boundary_lines: Vec<(usize, String, Option<String>)> = Vec::new();
        let mut amp_for_block: Option<String> = None;
        for (i, raw) in text.lines().enumerate() {
            let lno = i + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with("**") {
                continue;
            }
            if let Some(kw) = line.strip_prefix('*') {
                let name = kw
                    .split(',')
                    .next()
                    .unwrap_or("")
                    .trim()
                    .to_ascii_lowercase();
                block = match name.as_str() {
                    "node" => Block::Node,
                    "nset" => {
                        let set = option(line, "nset")
                            .ok_or_else(|| Error::parse(&path, lno, "*Nset without nset="))?;
                        if line.to_ascii_lowercase().contains("generate") {
                            return Err(Error::parse(
                                &path,
                                lno,
                                "*Nset, generate is not supported",
                            ));
                        }
                        Block::Nset(set.to_ascii_lowercase())
                    }
                    "amplitude" => {
                        let n = option(line, "name")
                            .ok_or_else(|| Error::parse(&path, lno, "*Amplitude without name="))?;
                        amplitudes.push(Amplitude {
                            name: n.to_ascii_lowercase(),
                            points: Vec::new(),
                        });
                        pending_amp_names.push((n.to_ascii_lowercase(), lno));
                        Block::Amplitude(amplitudes.len() - 1)
                    }
                    "dynamic" | "static" => Block::Step,
                    "boundary" => {
                        amp_for_block = option(line, "amplitude").map(|s| s.to_ascii_lowercase());
                        Block::Boundary(None)
                    }
                    _ => Block::None,
                };
                continue;
            }
            match &block {
                Block::None => {}
                Block::Node => {
                    let v = numbers(line, &path, lno)?;
                    if v.len() < 4 || v[0].fract() != 0.0 || v[0] < 1.0 {
                        return Err(Error::parse(&path, lno, "expected `label, x, y, z`"));
                    }
                    let idx = v[0] as usize - 1;
                    if nodes.len() <= idx {
                        nodes.resize(idx + 1, None);
                    }
                    nodes[idx] = Some(Vec3::new(v[1], v[2], v[3]));
                }
                Block::Nset(name) => {
                    let labels = numbers(line, &path, lno)?;
                    let mut ids = Vec::new();
                    for l in labels {
                        if l.fract() != 0.0 || !(1.0..=4.0).contains(&l) {
                            return Err(Error::parse(
                                &path,
                                lno,
                                format!("node label {l} is not one of the tet's nodes 1-4"),
                            ));
                        }
                        ids.push(l as usize - 1);
                    }
                    match nsets.iter_mut().find(|(n, _)| n == name) {
                        Some((_, v)) => v.extend(ids),
                        None => nsets.push((name.clone(), ids)),
                    }
                }
                Block::Amplitude(k) => {
                    let v = numbers(line, &path, lno)?;
                    if v.len() % 2 != 0 {
                        return Err(Error::parse(
                            &path,
                            lno,
                            "amplitude data must be time/value pairs",
                        ));
                    }
                    let pts = &mut amplitudes[*k].points;
                    for pair in v.chunks(2) {
                        if let Some(&(t_last, _)) = pts.last() {
                            if pair[0] < t_last {
                                return Err(Error::parse(
                                    &path,
                                    lno,
                                    "amplitude times must not decrease",
                                ));
                            }
                        }
                        pts.push((pair[0], pair[1]));
                    }
                }
                Block::Step => {
                    let v = numbers(line, &path, lno)?;
                    let tp = *v.get(1).or(v.first()).ok_or_else(|| {
                        Error::parse(&path, lno, "expected the step's time period")
                    })?;
                    if !(tp.is_finite() && tp > 0.0) {
                        return Err(Error::parse(
                            &path,
                            lno,
                            format!("time period {tp} must be > 0"),
                        ));
                    }
                    time_period = Some(tp);
                    block = Block::None;
                }
                Block::Boundary(_) => {
                    boundary_lines.push((lno, line.to_string(), amp_for_block.clone()));
                }
            }
        }
        for (lno, line, amp) in boundary_lines {
            let parts: Vec<&str> = line.split(',').map(str::trim).collect();
            if parts.len() < 2 {
                return Err(Error::parse(
                    &path,
                    lno,
                    "expected `node-or-set, first-dof[, last-dof[, magnitude]]`",
                ));
            }
            let targets: Vec<usize> = if let Ok(label) = parts[0].parse::<usize>() {
                if !(1..=4).contains(&label) {
                    return Err(Error::parse(
                        &path,
                        lno,
                        format!("node label {label} is not 1-4"),
                    ));
                }
                vec![label - 1]
            } else {
                let name = parts[0].to_ascii_lowercase();
                nsets
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, v)| v.clone())
                    .ok_or_else(|| {
                        Error::parse(&path, lno, format!("unknown node set {:?}", parts[0]))
                    })?
            };
            let dof = |s: &str| -> Result<usize> {
                match s.parse::<usize>() {
                    Ok(d) if (1..=6).contains(&d) => Ok(d - 1),
                    _ => Err(Error::parse(&path, lno, format!("DOF {s:?} must be 1-6"))),
                }
            };
            let first = dof(parts[1])?;
            let last = match parts.get(2) {
                Some(s) if !s.is_empty() => dof(s)?,
                _ => first,
            };
            let magnitude = match parts.get(3) {
                Some(s) if !s.is_empty() => match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => {
                        return Err(Error::parse(
                            &path,
                            lno,
                            format!("magnitude {s:?} is not a finite number"),
                        ))
                    }
                },
                _ => 0.0,
            };
            let drive = match &amp {
                None => {
                    if magnitude != 0.0 {
                        return Err(Error::parse(
                            &path,
                            lno,
                            "a non-zero magnitude needs an amplitude (constant displacements are not supported)",
                        ));
                    }
                    DofDrive::Fixed
                }
                Some(name) => {
                    let index =
                        amplitudes
                            .iter()
                            .position(|a| &a.name == name)
                            .ok_or_else(|| {
                                Error::parse(&path, lno, format!("unknown amplitude {name:?}"))
                            })?;
                    DofDrive::Amplitude {
                        index,
                        scale: magnitude,
                    }
                }
            };
            for &n in &targets {
                for slot in &mut dofs[n][first.min(last)..=first.max(last)] {
                    *slot = drive;
                }
            }
        }
        let time_period = time_period.ok_or_else(|| {
            Error::parse(&path, 0, "no *Dynamic or *Static step with a time period")
        })?;
        Ok(Self {
            time_period,
            amplitudes,
            dofs,
            nodes,
        })
    }

    /// Checks that the deck's `*Node` coordinates (if any) match the tet `x` to `tol` mm.
    pub fn check_nodes(&self, x: &[Vec3; 4], tol: f64) -> Result<()> {
        for (n, p) in self.nodes.iter().enumerate() {
            if let Some(p) = p {
                if n >= 4 || (p - x[n]).norm() > tol {
                    return Err(Error::Invalid(format!(
                        "deck node {} at ({}, {}, {}) does not match the particle file",
                        n + 1,
                        p.x,
                        p.y,
                        p.z
                    )));
                }
            }
        }
        Ok(())
    }

    /// Nodal DOFs `[u; θ]` (mm, rad) of the four nodes at time `t` (s).
    pub fn dofs_at(&self, t: f64) -> [Vec6; 4] {
        std::array::from_fn(|n| {
            Vec6::from_fn(|d, _| match self.dofs[n][d] {
                DofDrive::Fixed => 0.0,
                DofDrive::Amplitude { index, scale } => scale * self.amplitudes[index].value(t),
            })
        })
    }
}

/// Reads a Workbench particle file of one tet: lines `n x y z d` (mm), `#` comments; exactly
/// nodes 0–3. Returns positions and diameters.
pub fn read_particles(text: &str, path: impl AsRef<Path>) -> Result<([Vec3; 4], [f64; 4])> {
    let path = path.as_ref();
    let mut x = [Vec3::zeros(); 4];
    let mut d = [f64::NAN; 4];
    let mut seen = [false; 4];
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| Error::parse(path, i + 1, "expected `n x y z d`"))?;
        if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
            return Err(Error::parse(
                path,
                i + 1,
                format!("`n x y z d`: {bad} is not a finite number"),
            ));
        }
        if v.len() != 5 || v[0].fract() != 0.0 || !(0.0..=3.0).contains(&v[0]) {
            return Err(Error::parse(
                path,
                i + 1,
                "expected `n x y z d` with n in 0-3",
            ));
        }
        let n = v[0] as usize;
        if seen[n] {
            return Err(Error::parse(path, i + 1, format!("node {n} listed twice")));
        }
        if !(v[1..].iter().all(|c| c.is_finite()) && v[4] >= 0.0) {
            return Err(Error::parse(
                path,
                i + 1,
                "non-finite coordinate or negative diameter",
            ));
        }
        seen[n] = true;
        x[n] = Vec3::new(v[1], v[2], v[3]);
        d[n] = v[4];
    }
    if let Some(n) = seen.iter().position(|s| !s) {
        return Err(Error::parse(
            path,
            0,
            format!("node {n} missing (need nodes 0-3)"),
        ));
    }
    Ok((x, d))
}

/// Options of a single-tet run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SingleTetOptions {
    /// Time step, s (0.01 in the OAS study).
    pub dt: f64,
    /// Volumetric strain definition (the OAS histories use [`VolumetricStrain::Linear`]).
    pub volumetric: VolumetricStrain,
    /// Facet normal and area choice.
    pub normal: FacetNormal,
}

impl Default for SingleTetOptions {
    fn default() -> Self {
        Self {
            dt: 0.01,
            volumetric: VolumetricStrain::Nonlinear,
            normal: FacetNormal::Projected,
        }
    }
}

/// Per-step facet histories: `rows[k][f] = [σ_N, |σ_T|, e_N, |e_T|]` (MPa, MPa, –, –).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SingleTetHistory {
    /// Step numbers.
    pub steps: Vec<usize>,
    /// Times, s.
    pub times: Vec<f64>,
    /// Values per step and facet.
    pub rows: Vec<[[f64; 4]; 12]>,
}

impl SingleTetHistory {
    /// Writes the TSV table (header `step time sN_0 sT_0 eN_0 eT_0 … eT_11`).
    pub fn write_tsv(&self, mut w: impl Write) -> std::io::Result<()> {
        write!(w, "step\ttime")?;
        for f in 0..12 {
            write!(w, "\tsN_{f}\tsT_{f}\teN_{f}\teT_{f}")?;
        }
        writeln!(w)?;
        for ((s, t), row) in self.steps.iter().zip(&self.times).zip(&self.rows) {
            write!(w, "{s}\t{t:.6e}")?;
            for v in row.iter().flatten() {
                write!(w, "\t{v:.10e}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    }

    /// Writes the TSV table to a file.
    pub fn write_tsv_file(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let f = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let mut w = std::io::BufWriter::new(f);
        self.write_tsv(&mut w).map_err(|e| Error::io(path, e))?;
        w.flush().map_err(|e| Error::io(path, e))
    }

    /// Largest |σ_N| or |σ_T| over all steps and facets, MPa.
    pub fn peak_stress(&self) -> f64 {
        self.rows
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v[0].abs()).max(v[1].abs()))
    }
}

/// Runs a case: `x`, `d` are the tet's node positions and particle diameters (mm).
pub fn run_single_tet<L: FacetLaw>(
    law: &L,
    x: &[Vec3; 4],
    d: &[f64; 4],
    case: &SingleTetCase,
    opts: &SingleTetOptions,
) -> Result<SingleTetHistory> {
    if !(opts.dt.is_finite() && opts.dt > 0.0) {
        return Err(Error::param("dt", opts.dt, "must be finite and > 0"));
    }
    let n = (case.time_period / opts.dt + 1e-9).floor() as usize;
    if n == 0 {
        return Err(Error::param(
            "dt",
            opts.dt,
            "longer than the case's time period",
        ));
    }
    // The history keeps every step (step, time, 12 × 4 values: 400 bytes), in vectors that
    // grow by doubling (up to 2× that at the end): refuse what the machine cannot hold.
    let per_step = (std::mem::size_of::<usize>()
        + std::mem::size_of::<f64>()
        + std::mem::size_of::<[[f64; 4]; 12]>()) as f64;
    crate::lab::estimate::check_memory(
        &format!("a single-tet history of {n} steps (dt = {} s)", opts.dt),
        2.0 * per_step * n as f64,
        crate::lab::estimate::available_memory(),
        "use a larger dt",
    )?;
    let v0 = crate::mechanics::kinematics::signed_volume(x);
    if !(v0.is_finite() && v0.abs() > 0.0) {
        return Err(Error::Geometry(format!("single tet has volume {v0}")));
    }
    let r = [d[0] / 2.0, d[1] / 2.0, d[2] / 2.0, d[3] / 2.0];
    let facets = tessellate_tet(x, &r, 0, [0, 1, 2, 3], opts.normal);
    let mut states = [L::State::default(); 12];
    let mut out = SingleTetHistory::default();
    for k in 1..=n {
        let t = k as f64 * opts.dt;
        let q = case.dofs_at(t);
        let u: [Vec3; 4] = std::array::from_fn(|a| Vec3::new(q[a][0], q[a][1], q[a][2]));
        let e_v = tet_volumetric_strain(x, &u, opts.volumetric);
        let mut row = [[0.0; 4]; 12];
        for (f, facet) in facets.iter().enumerate() {
            let [a, b] = FACET_EDGES[f];
            let e = facet_strain(facet, &x[a], &x[b], &q[a], &q[b]);
            let info = FacetInfo {
                length: facet.length,
                area: facet.mechanics_area(opts.normal),
            };
            states[f] = law.update(&info, &states[f], &FacetStrain { e, e_v });
            let s = L::traction(&states[f]);
            if !(s.iter().all(|v| v.is_finite())) {
                return Err(Error::Diverged {
                    step: k,
                    time: t,
                    facet: Some(f),
                    node: None,
                    message: "non-finite facet stress".into(),
                });
            }
            row[f] = [s[0], s[1].hypot(s[2]), e[0], e[1].hypot(e[2])];
        }
        out.steps.push(k);
        out.times.push(t);
        out.rows.push(row);
    }
    Ok(out)
}

/// One call for the command line: reads the particle file, the case deck (checking its node
/// coordinates against the particles to 1e-6 mm) and a parameter file (our JSON or the jax-ldpm
/// key set), and runs the case with the default [`crate::law::LawVariants`].
pub fn run_files(
    particles: impl AsRef<Path>,
    case: impl AsRef<Path>,
    params: impl AsRef<Path>,
    opts: &SingleTetOptions,
) -> Result<SingleTetHistory> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| Error::io(p, e));
    let (x, d) = read_particles(&read(particles.as_ref())?, particles.as_ref())?;
    let deck = SingleTetCase::from_file(case)?;
    deck.check_nodes(&x, 1e-6)?;
    let p = crate::law::Ldpm2011Params::from_json_any(&read(params.as_ref())?)?;
    let law = crate::law::Ldpm2011::new(p)?;
    run_single_tet(&law, &x, &d, &deck, opts)
}

/// Reads an OAS `elemental_stress_strain_*` file (columns `step time` then per facet
/// `stress_f_0..2 strain_f_0..2`, stresses in Pa) into MPa.
pub fn read_oas_history(text: &str, path: impl AsRef<Path>) -> Result<SingleTetHistory> {
    let path = path.as_ref();
    let mut out = SingleTetHistory::default();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| Error::parse(path, i + 1, "non-numeric field"))?;
        if v.len() != 2 + 12 * 6 {
            return Err(Error::parse(
                path,
                i + 1,
                format!("expected 74 columns, found {}", v.len()),
            ));
        }
        let mut row = [[0.0; 4]; 12];
        for (f, r) in row.iter_mut().enumerate() {
            let c = &v[2 + 6 * f..2 + 6 * f + 6];
            *r = [
                c[0] * 1e-6,
                (c[1] * 1e-6).hypot(c[2] * 1e-6),
                c[3],
                c[4].hypot(c[5]),
            ];
        }
        out.steps.push(v[0] as usize);
        out.times.push(v[1]);
        out.rows.push(row);
    }
    Ok(out)
}

/// Worst differences between two histories (same steps).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistoryDifference {
    /// Peak |σ_N|, |σ_T| of the reference, MPa.
    pub peak: f64,
    /// Worst |Δσ_N|, MPa.
    pub sigma_n: f64,
    /// Worst |Δσ_T|, MPa.
    pub sigma_t: f64,
    /// Worst |Δe_N| and |Δe_T|.
    pub strain: f64,
    /// Step and facet of the worst stress difference.
    pub at: (usize, usize),
}

impl HistoryDifference {
    /// Worst stress difference relative to the peak.
    pub fn relative(&self) -> f64 {
        self.sigma_n.max(self.sigma_t) / self.peak
    }
}

/// Compares `ours` with `reference` step by step; instants where the reference |e_N| <
/// `skip_en` (branch decided by rounding noise) are skipped for that facet.
pub fn compare_histories(
    ours: &SingleTetHistory,
    reference: &SingleTetHistory,
    skip_en: f64,
) -> Result<HistoryDifference> {
    if ours.rows.len() != reference.rows.len() {
        return Err(Error::Invalid(format!(
            "histories have {} and {} steps",
            ours.rows.len(),
            reference.rows.len()
        )));
    }
    let mut d = HistoryDifference {
        peak: reference.peak_stress(),
        sigma_n: 0.0,
        sigma_t: 0.0,
        strain: 0.0,
        at: (0, 0),
    };
    for (k, (a, b)) in ours.rows.iter().zip(&reference.rows).enumerate() {
        for f in 0..12 {
            d.strain = d
                .strain
                .max((a[f][2] - b[f][2]).abs())
                .max((a[f][3] - b[f][3]).abs());
            if b[f][2].abs() < skip_en {
                continue;
            }
            let dn = (a[f][0] - b[f][0]).abs();
            let dt = (a[f][1] - b[f][1]).abs();
            if dn.max(dt) > d.sigma_n.max(d.sigma_t) {
                d.at = (reference.steps[k], f);
            }
            d.sigma_n = d.sigma_n.max(dn);
            d.sigma_t = d.sigma_t.max(dt);
        }
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DECK: &str =
        "*Heading\n** comment\n*Node\n 1, 0., 0., 0.\n*Nset, nset=fixed\n 1, 3, 4,\n\
*Amplitude, name=Amp-1, time=TOTAL TIME\n 0., 0., 1., 0.5,\n 2., -0.5\n\
*Dynamic, Explicit, direct user control\n2.5e-05, 2.0\n\
*Boundary, amplitude=Amp-1\n2, 1, 1, 2.\n*Boundary\nfixed, 1, 6\n";

    #[test]
    fn parses_deck_and_interpolates() {
        let c = SingleTetCase::parse_inp(DECK, "t.inp").unwrap();
        assert_eq!(c.time_period, 2.0);
        assert_eq!(c.amplitudes[0].value(0.5), 0.25);
        assert_eq!(c.amplitudes[0].value(1.5), 0.0);
        assert_eq!(c.amplitudes[0].value(9.0), -0.5);
        let q = c.dofs_at(1.0);
        assert_eq!(q[1][0], 1.0);
        assert!(q
            .iter()
            .enumerate()
            .all(|(n, v)| (0..6).all(|d| (n, d) == (1, 0) || v[d] == 0.0)));
    }

    #[test]
    fn non_finite_deck_numbers_name_their_line() {
        // Line 8 holds the second row of the amplitude table.
        for (from, to) in [
            (" 2., -0.5", " 2., nan"),
            (" 2., -0.5", " inf, -0.5"),
            ("2, 1, 1, 2.", "2, 1, 1, NaN"),
        ] {
            let bad = DECK.replace(from, to);
            let line = bad.lines().position(|l| l == to).unwrap() + 1;
            let e = SingleTetCase::parse_inp(&bad, "t.inp")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(&format!("t.inp:{line}:")), "{to}: {e}");
            assert!(e.contains("finite"), "{to}: {e}");
        }
        let e = read_particles("0 0 0 nan 1\n", "p.dat")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("p.dat:1:") && e.contains("finite"), "{e}");
    }

    #[test]
    fn deck_errors_name_the_line() {
        let bad = DECK.replace("2, 1, 1, 2.", "2, 7, 7, 2.");
        let e = SingleTetCase::parse_inp(&bad, "t.inp")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.inp:13:") && e.contains("DOF"), "{e}");
        let bad = DECK.replace("amplitude=Amp-1", "amplitude=Amp-9");
        let e = SingleTetCase::parse_inp(&bad, "t.inp")
            .unwrap_err()
            .to_string();
        assert!(e.contains("amp-9"), "{e}");
        let e = read_particles("0 0 0 0 1\n1 1 0 0 1\n", "p.dat")
            .unwrap_err()
            .to_string();
        assert!(e.contains("node 2 missing"), "{e}");
    }

    #[test]
    fn tsv_header_and_rows() {
        let h = SingleTetHistory {
            steps: vec![1],
            times: vec![0.01],
            rows: vec![[[1.0, 2.0, 3.0, 4.0]; 12]],
        };
        let mut buf = Vec::new();
        h.write_tsv(&mut buf).unwrap();
        let s = String::from_utf8(buf).unwrap();
        let mut lines = s.lines();
        let head: Vec<&str> = lines.next().unwrap().split('\t').collect();
        assert_eq!(head.len(), 2 + 48);
        assert_eq!(
            &head[..6],
            &["step", "time", "sN_0", "sT_0", "eN_0", "eT_0"]
        );
        assert_eq!(head[49], "eT_11");
        assert_eq!(lines.next().unwrap().split('\t').count(), 50);
    }
}

/// The load-case decks of the single-tet study (cases 1–7), built in. The decks name nodes by
/// number; their node coordinates are those of the regular tet.
const BUILTIN_DECKS: [&str; 7] = [
    include_str!("../../tests/data/single_tet/regular/cases/case1.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case2.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case3.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case4.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case5.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case6.inp"),
    include_str!("../../tests/data/single_tet/regular/cases/case7.inp"),
];

/// Built-in load case `k` (1–7) of the single-tet study. The loading is defined per node
/// number, so it applies to any tet whose nodes are numbered 0–3 (the node coordinates of the
/// built-in decks are not checked against the tet).
pub fn builtin_case(k: usize) -> Result<SingleTetCase> {
    if !(1..=7).contains(&k) {
        return Err(Error::param(
            "case",
            k,
            "built-in single-tet cases are 1 to 7",
        ));
    }
    SingleTetCase::parse_inp(BUILTIN_DECKS[k - 1], format!("<built-in case{k}.inp>"))
}

/// Like [`run_files`], with a built-in load case (see [`builtin_case`]) instead of a deck file.
pub fn run_builtin(
    particles: impl AsRef<Path>,
    case: usize,
    params: impl AsRef<Path>,
    opts: &SingleTetOptions,
) -> Result<SingleTetHistory> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| Error::io(p, e));
    let (x, d) = read_particles(&read(particles.as_ref())?, particles.as_ref())?;
    let deck = builtin_case(case)?;
    let p = crate::law::Ldpm2011Params::from_json_any(&read(params.as_ref())?)?;
    let law = crate::law::Ldpm2011::new(p)?;
    run_single_tet(&law, &x, &d, &deck, opts)
}

#[cfg(test)]
mod builtin_tests {
    use super::*;

    #[test]
    fn builtin_cases_parse_and_match_the_regular_tet() {
        let h = 0.5 * 3f64.sqrt();
        let x = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.5, h, 0.0),
            Vec3::new(0.5, h / 3.0, (2.0f64 / 3.0).sqrt()),
        ];
        for k in 1..=7 {
            let c = builtin_case(k).unwrap();
            c.check_nodes(&x, 1e-6).unwrap();
        }
        assert!(builtin_case(0).is_err());
        assert!(builtin_case(8).is_err());
    }
}
