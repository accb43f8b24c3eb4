//! Case files: one TOML file describes a whole virtual test (specimen, mix, material, test,
//! solver, output). See the user guide for the full key list.
//!
//! Errors name the offending key and its line in the file.
//!
//! The words of a case file are typed: `specimen.shape` and its sizes are a
//! [`Shape`], and `test.kind`, `test.platens`, `solver.kind`,
//! `solver.tangent` and `output.vtu_encoding` are enums ([`TestKind`], [`CompressionPlatens`],
//! [`SolverKind`], [`NewtonTangent`], [`VtuEncoding`]) that the sections hold, read and
//! written by their names ([`Vocabulary`]). A name outside a vocabulary is refused when the
//! file is read, at its key and line; the rest of the crate matches on the variants.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::domain::{Shape, ShapeInput};
use crate::error::{Error, Result};
use crate::io::vtu::VtuEncoding;
use crate::solver::quasi_static::NewtonTangent;

mod vocabulary;
pub use vocabulary::{CompressionPlatens, SolverKind, TestKind, Vocabulary};

/// `[specimen]`: the shape and size, a mesh file, or an existing Workbench mesostructure. The
/// keys are the command-line form of a [`Shape`]; [`Case::specimen_shape`] reads them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSection {
    /// `prism | cylinder | dogbone | notched-prism | mesh` ([`Shape::parse`]).
    #[serde(default = "default_shape")]
    pub shape: String,
    /// Sizes in mm, as for `ldpm generate --size`.
    #[serde(default)]
    pub size: Vec<f64>,
    /// Closed triangle mesh (STL or OBJ) for `shape = "mesh"`.
    #[serde(default)]
    pub mesh: Option<PathBuf>,
    /// `dir/prefix` of an existing Chrono Workbench mesostructure to run instead of generating
    /// one: `<dir>/<prefix>-data-particles.dat` and `<dir>/<prefix>-data-tets.dat` are read and
    /// re-tessellated. `shape` and `size` then describe it (its nominal section and, for a
    /// notched prism, its geometry; `size` is checked against the nodes' extent).
    #[serde(default)]
    pub workbench: Option<PathBuf>,
    /// Nominal minimum particle size d0 of the `workbench` mesostructure, mm (its files do not
    /// store it; surface nodes act with 1.1·d0). Default: `[mix] d0`.
    #[serde(default)]
    pub d0: Option<f64>,
}

fn default_shape() -> String {
    "prism".into()
}

/// `[mix]`: mix design and size distribution (ignored with `workbench`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixSection {
    /// Minimum simulated particle diameter d0, mm.
    pub d0: f64,
    /// Maximum aggregate size da, mm.
    pub da: f64,
    /// Fuller exponent n_F (0 < n_F < 3).
    #[serde(default = "default_fuller")]
    pub fuller_exponent: f64,
    /// Cement content, kg/m³.
    pub cement: f64,
    /// Water/cement ratio.
    pub water_cement: f64,
    /// Entrapped air volume fraction.
    #[serde(default = "default_air")]
    pub air: f64,
    /// Random seed of the mesostructure.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Minimum surface-to-surface gap between particles in units of d0 (≥ 0; default 0.2).
    #[serde(default = "default_gap")]
    pub gap: f64,
    /// Surface-node spacing h, mm (> 0; default 1.5·d0).
    #[serde(default)]
    pub surface_spacing: Option<f64>,
    /// Skip the particles that cannot be placed (and report the deficit in the summary)
    /// instead of failing (default false).
    #[serde(default)]
    pub skip_unplaced: bool,
    /// Move the curved faces' surface nodes along their normal so that the tets fill the
    /// specimen's volume exactly (default false: nodes on the surface; docs/meshing.md).
    #[serde(default)]
    pub conform_volume: bool,
}

fn default_gap() -> f64 {
    0.2
}
fn default_fuller() -> f64 {
    0.5
}
fn default_air() -> f64 {
    0.03
}
fn default_seed() -> u64 {
    1
}

/// `[material]`: a parameter preset plus overrides by parameter name.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MaterialSection {
    /// Preset name (`benchmark-2026`, `cusatis2011-sec3`, `cusatis2011-sec4`,
    /// `cusatis2011-sec5.1`, `single-tet`).
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Parameter overrides by name (e.g. `E0 = 60273.0`), in the units of the parameter docs.
    #[serde(flatten)]
    pub overrides: BTreeMap<String, f64>,
}

fn default_preset() -> String {
    "benchmark-2026".into()
}

/// `[test]`: which experiment and its loading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestSection {
    /// `unconfined-compression | uniaxial-strain | direct-tension | free-vibration |
    /// hydrostatic | triaxial | three-point-bending` ([`TestKind`]).
    #[serde(deserialize_with = "test_kind")]
    pub kind: TestKind,
    /// `sliding | bonded | sliding-tilting` platens (unconfined compression; default sliding;
    /// [`CompressionPlatens`]).
    #[serde(default, deserialize_with = "test_platens")]
    pub platens: CompressionPlatens,
    /// Velocity of the moving platen or grip, mm/s.
    #[serde(default)]
    pub velocity: Option<f64>,
    /// Duration of the constant-acceleration start, s.
    #[serde(default)]
    pub ramp_time: Option<f64>,
    /// End time, s.
    #[serde(default)]
    pub end_time: Option<f64>,
    /// Hydrostatic: the final pressure (default 300); triaxial: the confining pressure σ_c
    /// (default 0), MPa.
    #[serde(default)]
    pub confinement: Option<f64>,
    /// Triaxial: duration of the confinement ramp, s (default 0.01).
    #[serde(default)]
    pub confinement_time: Option<f64>,
    /// Triaxial: hold at σ_c before the axial loading, s (default 0.002).
    #[serde(default)]
    pub hold_time: Option<f64>,
    /// Quasi-static runs: platen strain at the end (default: the strain the explicit protocol
    /// reaches, `velocity·(end_time − ramp_time/2)/L`).
    #[serde(default)]
    pub end_strain: Option<f64>,
    /// Three-point bending: distance between the supports on the elastic arms, mm (default
    /// 1126, the study's rig; must exceed the core's length LX).
    #[serde(default)]
    pub span: Option<f64>,
    /// Three-point bending: length of each elastic arm beyond its support, mm (default 12.5:
    /// the study's 525.5 mm arms on its 100 mm core).
    #[serde(default)]
    pub overhang: Option<f64>,
    /// Unconfined compression, direct tension, three-point bending: stop the run once the
    /// load has fallen below this fraction of its peak after the peak (0 ≤ f < 1; default 0,
    /// run to the end). Checked on every curve row (about 1000 over the run; explicit and
    /// quasi-static); `summary.json` then gives `stopped_below_peak_at`.
    #[serde(default)]
    pub stop_below_peak: Option<f64>,
    /// Three-point bending, quasi-static: follow the crack-mouth opening (indirect control) up
    /// to this CMOD, mm, instead of the time — the softening branch past the peak. The load
    /// strip moves down by `velocity · λ` (mm) with the pseudo-time λ (s, no ramp) solved for at
    /// each CMOD step; λ is the time column of the curve and `end_time`/`ramp_time` are not
    /// used. With it, `solver.increment` is the CMOD of the first load step, mm (default
    /// end_cmod / 100).
    #[serde(default)]
    pub end_cmod: Option<f64>,
    /// Free vibration: peak force in x, N (default 50).
    #[serde(default)]
    pub force: Option<f64>,
    /// Free vibration: the force falls back to 0 at this time, s (default 0.01004).
    #[serde(default)]
    pub release_time: Option<f64>,
    /// Free vibration: the force acts on the node nearest this point, mm (default the top
    /// corner `(x_max, y_max, z_max)` of the specimen).
    #[serde(default)]
    pub load_point: Option<[f64; 3]>,
    /// Free vibration: the monitored node is the one nearest this point, mm (default the
    /// benchmark point scaled to the specimen's box, (0.402, 0.43, 0.8995) × size).
    #[serde(default)]
    pub monitor_point: Option<[f64; 3]>,
    /// Free vibration: sampling interval of the record, s (default 1e-5).
    #[serde(default)]
    pub sample_interval: Option<f64>,
    /// Free vibration: lower end of the frequency search, Hz (default 200).
    #[serde(default)]
    pub min_frequency: Option<f64>,
    /// Free vibration: upper end of the frequency search, Hz (default 10 000).
    #[serde(default)]
    pub max_frequency: Option<f64>,
}

/// `time_step = "auto"` or a number of seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum TimeStep {
    /// `"auto"`: the solver's stable estimate times its safety factor.
    Auto(String),
    /// A fixed step, s.
    Fixed(f64),
}

/// `[solver]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// `explicit | quasi-static` (default explicit; [`SolverKind`]).
    #[serde(default, deserialize_with = "solver_kind")]
    pub kind: SolverKind,
    /// `"auto"` or seconds.
    #[serde(default = "default_dt")]
    pub time_step: TimeStep,
    /// Uniform mass-scaling factor (≥ 1; explicit only).
    #[serde(default = "default_one")]
    pub mass_scaling: f64,
    /// Target time step of selective (nodal) mass scaling, s (> 0; explicit only; default
    /// none): see [`crate::solver::ExplicitOptions::target_time_step`].
    #[serde(default)]
    pub target_time_step: Option<f64>,
    /// Quasi-static: the first load step — for unconfined compression and direct tension the
    /// platen-strain increment (default end_strain / 100), for the other kinds a fraction of
    /// the test's end time (default 0.01); later steps grow after easy convergence, up to 4×.
    #[serde(default)]
    pub increment: Option<f64>,
    /// Quasi-static: relative residual tolerance (default 1e-6).
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Quasi-static: Levenberg–Marquardt damping μ of the Newton corrections where the line
    /// search finds no decrease (0 = off, the default; ≥ 0;
    /// [`crate::solver::quasi_static::QuasiStaticOptions::damping`]). It changes the path of the
    /// iterations, not the converged solution.
    #[serde(default)]
    pub damping: Option<f64>,
    /// Quasi-static: Newton tangent, `consistent | secant | elastic` (default consistent;
    /// [`NewtonTangent`] by its [`Vocabulary`] names).
    #[serde(
        default,
        deserialize_with = "solver_tangent",
        serialize_with = "by_name"
    )]
    pub tangent: NewtonTangent,
    /// Explicit: run a fixed `time_step` even when it is above the stable estimate (default
    /// false: such a step is refused, naming both numbers). The run is still watched by the
    /// blow-up guard ([`crate::solver::ExplicitOptions::blowup_guard`]).
    #[serde(default)]
    pub force_time_step: bool,
}

fn default_dt() -> TimeStep {
    TimeStep::Auto("auto".into())
}
fn default_one() -> f64 {
    1.0
}

impl Default for SolverSection {
    fn default() -> Self {
        SolverSection {
            kind: SolverKind::default(),
            time_step: default_dt(),
            mass_scaling: 1.0,
            target_time_step: None,
            increment: None,
            tolerance: None,
            damping: None,
            tangent: NewtonTangent::default(),
            force_time_step: false,
        }
    }
}

/// `[output]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output directory.
    #[serde(default = "default_dir")]
    pub dir: PathBuf,
    /// Write a VTU frame every this many curve rows (0 = none).
    #[serde(default)]
    pub vtu_every: usize,
    /// How the VTU frames are stored: `"compressed"` (default; zlib-compressed binary),
    /// `"binary"` (uncompressed binary) or `"ascii"` (human-readable text, several times
    /// larger). All three are read by ParaView.
    #[serde(default, deserialize_with = "output_vtu_encoding")]
    pub vtu_encoding: VtuEncoding,
    /// Replace the files of an earlier run in `dir` (default false: a directory that holds
    /// a run's files is refused; `ldpm run --overwrite` sets it too).
    #[serde(default)]
    pub overwrite: bool,
}

fn default_dir() -> PathBuf {
    PathBuf::from("ldpm-out")
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            dir: default_dir(),
            vtu_every: 0,
            vtu_encoding: VtuEncoding::default(),
            overwrite: false,
        }
    }
}

/// Reads the name of a [`Vocabulary`] value at key `key` (`section.key`); a name outside the
/// vocabulary is a serde error, `{key} = "{name}": {expected}` (toml adds the value's span, so
/// [`Case::from_toml`] names its line).
fn by_key<'de, D: Deserializer<'de>, T: Vocabulary>(
    d: D,
    key: &str,
    expected: impl FnOnce() -> String,
) -> std::result::Result<T, D::Error> {
    let name = String::deserialize(d)?;
    T::parse(&name)
        .map_err(|_| serde::de::Error::custom(format!("{key} = \"{name}\": {}", expected())))
}

fn test_kind<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<TestKind, D::Error> {
    by_key(d, "test.kind", || {
        format!(
            "unknown test (expected one of {})",
            TestKind::ALL.map(TestKind::name).join(", ")
        )
    })
}

fn test_platens<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<CompressionPlatens, D::Error> {
    by_key(d, "test.platens", || {
        format!("expected {}", CompressionPlatens::names_or())
    })
}

fn solver_kind<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<SolverKind, D::Error> {
    by_key(d, "solver.kind", || {
        format!("expected {}", SolverKind::names_or())
    })
}

fn solver_tangent<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<NewtonTangent, D::Error> {
    by_key(d, "solver.tangent", || {
        format!("expected {}", NewtonTangent::names_or())
    })
}

fn output_vtu_encoding<'de, D: Deserializer<'de>>(
    d: D,
) -> std::result::Result<VtuEncoding, D::Error> {
    by_key(d, "output.vtu_encoding", || {
        format!("expected {}", VtuEncoding::names_or())
    })
}

/// Writes a [`Vocabulary`] value as its name (the case-file form).
fn by_name<S: Serializer, T: Vocabulary>(v: &T, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_str(v.name())
}

/// A whole case file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// `[specimen]`.
    pub specimen: SpecimenSection,
    /// `[mix]` (required unless `specimen.workbench` is given).
    #[serde(default)]
    pub mix: Option<MixSection>,
    /// `[material]`.
    pub material: MaterialSection,
    /// `[test]`.
    pub test: TestSection,
    /// `[solver]`.
    #[serde(default)]
    pub solver: SolverSection,
    /// `[output]`.
    #[serde(default)]
    pub output: OutputSection,
}

/// The table a line opens (`[name]` → `name`), if it is a table header.
fn header_of(line: &str) -> Option<&str> {
    let t = line.trim();
    let inner = t.strip_prefix('[')?.split(']').next()?;
    Some(inner.trim())
}

/// 1-based line of `key =` inside table `section` of `text` (any table if `section` is empty),
/// and the line of the table's header (0 if absent).
fn find_key(text: &str, section: &str, key: &str) -> (Option<usize>, usize) {
    let mut current = "";
    let mut header = 0;
    for (i, l) in text.lines().enumerate() {
        if let Some(h) = header_of(l) {
            current = h;
            if h == section {
                header = i + 1;
            }
            continue;
        }
        if !section.is_empty() && current != section {
            continue;
        }
        let t = l.trim_start();
        let t = t
            .strip_prefix('"')
            .and_then(|r| r.strip_prefix(key))
            .and_then(|r| r.strip_prefix('"'))
            .or_else(|| t.strip_prefix(key));
        if t.is_some_and(|r| r.trim_start().starts_with('=')) {
            return (Some(i + 1), header);
        }
    }
    (None, header)
}

/// 1-based line of `key =` inside table `section` of `text`; falls back to the table's header
/// line, then to 0 when neither is found.
fn line_in(text: &str, section: &str, key: &str) -> usize {
    let (line, header) = find_key(text, section, key);
    line.unwrap_or(header)
}

/// 1-based line of the first occurrence of `key =` in `text` (0 if not found).
fn line_of_key(text: &str, key: &str) -> usize {
    line_in(text, "", key)
}

/// Levenshtein distance of two short ASCII-ish strings (for "did you mean" hints).
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            let sub = prev + usize::from(!ca.eq_ignore_ascii_case(cb));
            row[j + 1] = sub.min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidate closest to `key` (at most 2 edits, or a third of its length), if any.
fn closest<'a>(key: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = 2.max(key.chars().count() / 3);
    candidates
        .into_iter()
        .map(|c| (edit_distance(key, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// A serde message about an unknown field (``unknown field `x`, expected one of `a`, `b` ``)
/// with a "did you mean" hint when one of the expected keys is close; other messages as they
/// are.
fn with_suggestion(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message.to_string();
    };
    let Some((key, expected)) = rest.split_once('`') else {
        return message.to_string();
    };
    let names: Vec<&str> = expected
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|n| !n.is_empty())
        .collect();
    let mut out = format!("unknown key `{key}`{expected}");
    if let Some(c) = closest(key, names.iter().copied()) {
        out.push_str(&format!("; did you mean `{c}`?"));
    }
    out
}

/// Checks the `[material]` table before it is deserialised: `preset` must name a preset, and
/// every other key must be a parameter of [`Ldpm2011Params::NAMES`] (any letter case, so the
/// documented `E0` is `e0`) with a numeric value that the preset accepts. Returns the keys
/// written in another case than their canonical name, as `(written, canonical)`.
///
/// A file that is not valid TOML is left to the deserialiser's message.
fn check_material_table(text: &str, path: &Path) -> Result<Vec<(String, String)>> {
    use crate::law::Ldpm2011Params;
    let Ok(table) = text.parse::<toml::Table>() else {
        return Ok(Vec::new());
    };
    let Some(toml::Value::Table(material)) = table.get("material") else {
        return Ok(Vec::new());
    };
    let at = |key: &str, msg: String| Error::parse(path, line_in(text, "material", key), msg);
    let preset = match material.get("preset") {
        None => default_preset(),
        Some(toml::Value::String(p)) => p.clone(),
        Some(v) => {
            return Err(at(
                "preset",
                format!("material.preset = {v}: expected a preset name in quotes"),
            ))
        }
    };
    let mut params = Ldpm2011Params::preset(&preset).map_err(|_| {
        at(
            "preset",
            format!(
                "material.preset = \"{preset}\": unknown preset (expected one of {})",
                Ldpm2011Params::PRESETS.join(", ")
            ),
        )
    })?;
    let mut renames = Vec::new();
    let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
    for (key, value) in material {
        if key == "preset" {
            continue;
        }
        let Some(name) = Ldpm2011Params::NAMES
            .iter()
            .find(|n| n.eq_ignore_ascii_case(key))
            .copied()
        else {
            let hint = closest(
                key,
                std::iter::once("preset").chain(Ldpm2011Params::NAMES.iter().copied()),
            )
            .map_or(String::new(), |c| format!("did you mean `{c}`? "));
            return Err(at(
                key,
                format!(
                    "unknown key `{key}` in [material]: {hint}[material] takes `preset` and \
                     the parameter names {} (docs/law.md)",
                    Ldpm2011Params::NAMES.join(", ")
                ),
            ));
        };
        if let Some(first) = seen.insert(name, key) {
            return Err(at(
                key,
                format!("material.{key} sets parameter {name} again (already set as {first})"),
            ));
        }
        let v = match value {
            toml::Value::Float(v) => *v,
            toml::Value::Integer(v) => *v as f64,
            other => {
                return Err(at(
                    key,
                    format!("material.{key} = {other}: expected a number"),
                ))
            }
        };
        params
            .set(name, v)
            .map_err(|e| at(key, format!("material.{key}: {e}")))?;
        if key != name {
            renames.push((key.clone(), name.to_string()));
        }
    }
    Ok(renames)
}

impl Case {
    /// The specimen's [`Shape`], from `specimen.shape`, `specimen.size` and `specimen.mesh`
    /// ([`Shape::parse`]); an error names the key that is wrong and its line in `source` (the
    /// case text, read from `path`). [`Case::from_toml`] has checked this already.
    pub fn specimen_shape(&self, source: &str, path: &Path) -> Result<Shape> {
        let sp = &self.specimen;
        Shape::parse_located(&sp.shape, &sp.size, sp.mesh.as_deref()).map_err(|(input, e)| {
            let (key, message) = match (input, &sp.mesh) {
                // The message names the value.
                (ShapeInput::Name, _) => ("shape", format!("specimen.shape: {e}")),
                (ShapeInput::Sizes, _) => ("size", format!("specimen.size = {:?}: {e}", sp.size)),
                (ShapeInput::Mesh, Some(m)) => {
                    ("mesh", format!("specimen.mesh = \"{}\": {e}", m.display()))
                }
                // No `mesh` key to point at: the shape's line.
                (ShapeInput::Mesh, None) => ("shape", format!("specimen.mesh: {e}")),
            };
            Error::parse(path, line_in(source, "specimen", key), message)
        })
    }

    /// The material parameters of the case: the `[material] preset` with the overrides
    /// applied; errors point at the line of the preset or the override in `source` (the case
    /// text, read from `path`).
    pub fn material_params(&self, source: &str, path: &Path) -> Result<crate::law::Ldpm2011Params> {
        let line = |k: &str| Case::line_in(source, "material", k);
        let mut params = crate::law::Ldpm2011Params::preset(&self.material.preset)
            .map_err(|e| Error::parse(path, line("preset"), e.to_string()))?;
        for (k, v) in &self.material.overrides {
            params
                .set(k, *v)
                .map_err(|e| Error::parse(path, line(k), e.to_string()))?;
        }
        Ok(params)
    }

    /// Parses a case from TOML text; `path` is used in error messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Case> {
        let renames = check_material_table(text, path)?;
        let mut case: Case = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| {
                    let start = s.start.min(text.len());
                    text.as_bytes()[..start]
                        .iter()
                        .filter(|&&b| b == b'\n')
                        .count()
                        + 1
                })
                .unwrap_or(0);
            Error::parse(path, line, with_suggestion(e.message()))
        })?;
        for (written, name) in renames {
            if let Some(v) = case.material.overrides.remove(&written) {
                case.material.overrides.insert(name, v);
            }
        }
        case.check(text, path)?;
        Ok(case)
    }

    /// Reads and parses a case file.
    pub fn read(path: &Path) -> Result<Case> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Case::from_toml(&text, path)
    }

    fn check(&self, text: &str, path: &Path) -> Result<()> {
        let bad = |section: &str, key: &str, msg: String| {
            Err(Error::parse(path, line_in(text, section, key), msg))
        };
        let shape = self.specimen_shape(text, path)?;
        if let Some(wb) = &self.specimen.workbench {
            if matches!(shape, Shape::Mesh { .. }) {
                return bad(
                    "specimen",
                    "shape",
                    "specimen.shape = \"mesh\" cannot describe an imported Workbench \
                     mesostructure (use prism, cylinder, dogbone or notched-prism)"
                        .into(),
                );
            }
            if wb.file_name().is_none() {
                return bad(
                    "specimen",
                    "workbench",
                    format!(
                        "specimen.workbench = \"{}\": expected dir/prefix (e.g. \"out/ldpm\" \
                         for out/ldpm-data-particles.dat)",
                        wb.display()
                    ),
                );
            }
            match self.specimen.d0.or(self.mix.as_ref().map(|m| m.d0)) {
                None => {
                    return bad(
                        "specimen",
                        "workbench",
                        "specimen.workbench needs the mesostructure's d0: set specimen.d0 (mm) \
                         or give a [mix] with d0"
                            .into(),
                    )
                }
                Some(d0) if !(d0.is_finite() && d0 > 0.0) => {
                    let key = if self.specimen.d0.is_some() {
                        "d0"
                    } else {
                        "workbench"
                    };
                    return bad(
                        "specimen",
                        key,
                        format!("specimen.d0 = {d0}: must be > 0 (mm)"),
                    );
                }
                Some(_) => {}
            }
        }
        match &self.mix {
            None if self.specimen.workbench.is_some() => {}
            None => {
                return bad(
                    "specimen",
                    "[mix]",
                    "[mix] is required unless specimen.workbench is given (add a [mix] \
                     table with d0, da, cement, water_cement)"
                        .into(),
                )
            }
            Some(m) => {
                for (key, v) in [
                    ("d0", m.d0),
                    ("da", m.da),
                    ("cement", m.cement),
                    ("water_cement", m.water_cement),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return bad("mix", key, format!("mix.{key} = {v}: must be > 0"));
                    }
                }
                if m.da <= m.d0 {
                    return bad(
                        "mix",
                        "da",
                        format!("mix.da = {}: must exceed mix.d0 = {}", m.da, m.d0),
                    );
                }
                if !(m.fuller_exponent > 0.0 && m.fuller_exponent < 3.0) {
                    return bad(
                        "mix",
                        "fuller_exponent",
                        format!(
                            "mix.fuller_exponent = {}: must be in (0, 3)",
                            m.fuller_exponent
                        ),
                    );
                }
                if !(m.air.is_finite() && (0.0..1.0).contains(&m.air)) {
                    return bad(
                        "mix",
                        "air",
                        format!("mix.air = {}: must be in [0, 1)", m.air),
                    );
                }
                if !(m.gap.is_finite() && m.gap >= 0.0) {
                    return bad(
                        "mix",
                        "gap",
                        format!("mix.gap = {}: must be finite and >= 0 (units of d0)", m.gap),
                    );
                }
                if let Some(h) = m.surface_spacing {
                    if !(h.is_finite() && h > 0.0) {
                        return bad(
                            "mix",
                            "surface_spacing",
                            format!("mix.surface_spacing = {h}: must be > 0 (mm)"),
                        );
                    }
                }
            }
        }
        // (`test.kind`, `test.platens`, `solver.kind`, `solver.tangent`: checked when read.)
        if let TimeStep::Auto(s) = &self.solver.time_step {
            if s != "auto" {
                return bad(
                    "solver",
                    "time_step",
                    format!("solver.time_step = \"{s}\": expected \"auto\" or a number of seconds"),
                );
            }
        }
        if let TimeStep::Fixed(dt) = self.solver.time_step {
            if !(dt.is_finite() && dt > 0.0) {
                return bad(
                    "solver",
                    "time_step",
                    format!("solver.time_step = {dt}: must be > 0"),
                );
            }
        }
        if !(self.solver.mass_scaling.is_finite() && self.solver.mass_scaling >= 1.0) {
            return bad(
                "solver",
                "mass_scaling",
                format!(
                    "solver.mass_scaling = {}: must be >= 1",
                    self.solver.mass_scaling
                ),
            );
        }
        for (key, v) in [
            ("target_time_step", self.solver.target_time_step),
            ("increment", self.solver.increment),
            ("tolerance", self.solver.tolerance),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return bad("solver", key, format!("solver.{key} = {v}: must be > 0"));
                }
            }
        }
        if let Some(d) = self.solver.damping {
            if !(d.is_finite() && d >= 0.0) {
                return bad(
                    "solver",
                    "damping",
                    format!("solver.damping = {d}: must be >= 0"),
                );
            }
        }
        let t = &self.test;
        for (key, v) in [
            ("velocity", t.velocity),
            ("ramp_time", t.ramp_time),
            ("end_time", t.end_time),
            ("confinement_time", t.confinement_time),
            ("end_strain", t.end_strain),
            ("release_time", t.release_time),
            ("sample_interval", t.sample_interval),
            ("min_frequency", t.min_frequency),
            ("max_frequency", t.max_frequency),
            ("span", t.span),
            ("overhang", t.overhang),
            ("end_cmod", t.end_cmod),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return bad("test", key, format!("test.{key} = {v}: must be > 0"));
                }
            }
        }
        // A triaxial test without confinement (σ_c = 0, its default) or without a hold is valid.
        for (key, v) in [("confinement", t.confinement), ("hold_time", t.hold_time)] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return bad("test", key, format!("test.{key} = {v}: must be >= 0"));
                }
            }
        }
        if let Some(c) = t.end_cmod {
            if self.solver.kind != SolverKind::QuasiStatic {
                return bad(
                    "test",
                    "end_cmod",
                    format!(
                        "test.end_cmod = {c}: the CMOD control is a quasi-static one; give \
                         solver.kind = \"quasi-static\" or end the explicit run by end_time"
                    ),
                );
            }
        }
        if let Some(f) = t.stop_below_peak {
            if !(f.is_finite() && (0.0..1.0).contains(&f)) {
                return bad(
                    "test",
                    "stop_below_peak",
                    format!(
                        "test.stop_below_peak = {f}: must be a fraction of the peak load, \
                         0 <= f < 1 (0: run to the end)"
                    ),
                );
            }
        }
        if let (Some(span), Shape::NotchedPrism { lx, .. }) = (t.span, &shape) {
            if t.kind == TestKind::ThreePointBending && span <= *lx {
                return bad(
                    "test",
                    "span",
                    format!(
                        "test.span = {span} mm: must exceed the core's length LX = {lx} mm \
                         (the supports are on the elastic arms beyond the core)"
                    ),
                );
            }
        }
        if let Some(f) = t.force {
            if !f.is_finite() {
                return bad("test", "force", format!("test.force = {f}: must be finite"));
            }
        }
        for (key, p) in [
            ("load_point", t.load_point),
            ("monitor_point", t.monitor_point),
        ] {
            if let Some(p) = p {
                if !p.iter().all(|v| v.is_finite()) {
                    return bad("test", key, format!("test.{key} = {p:?}: must be finite"));
                }
            }
        }
        Ok(())
    }

    /// The 1-based line of `key` inside table `section` of the case text (the table's header
    /// line if the key is absent, 0 if the table is absent too): for callers that validate
    /// further and want their errors to point into the file.
    pub fn line_in(text: &str, section: &str, key: &str) -> usize {
        line_in(text, section, key)
    }

    /// The 1-based line of `key` inside table `section`, if the key is written there.
    pub fn key_line(text: &str, section: &str, key: &str) -> Option<usize> {
        find_key(text, section, key).0
    }

    /// Line (1-based) of a key in the original text, for callers that validate further
    /// (e.g. material overrides); 0 if not found.
    pub fn line_of(text: &str, key: &str) -> usize {
        line_of_key(text, key)
    }

    /// The keys a case file's text gives, table by table in file order: the serde defaults of
    /// [`Case`] do not record which keys were written, this re-reads `text` with the `toml`
    /// parser. Only the keys of the top-level tables (`[specimen]`, `[mix]`, …) are listed;
    /// each carries its 1-based line (0 if the line scan cannot find it). Text that is not
    /// valid TOML gives an empty list ([`Case::from_toml`] reports that error).
    pub fn keys_present(text: &str) -> Vec<GivenKey> {
        let Ok(table) = toml::from_str::<toml::Table>(text) else {
            return Vec::new();
        };
        let mut keys = Vec::new();
        for (section, value) in &table {
            if let toml::Value::Table(t) = value {
                for key in t.keys() {
                    keys.push(GivenKey {
                        section: section.clone(),
                        key: key.clone(),
                        line: find_key(text, section, key).0.unwrap_or(0),
                    });
                }
            }
        }
        keys.sort_by_key(|k| k.line);
        keys
    }
}

/// A key written in a case file ([`Case::keys_present`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GivenKey {
    /// The table it is in (`specimen`, `mix`, `material`, `test`, `solver`, `output`).
    pub section: String,
    /// The key.
    pub key: String,
    /// Its 1-based line in the file (0 if not found by the line scan).
    pub line: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[specimen]
shape = "prism"
size = [100.0, 100.0, 200.0]

[mix]
d0 = 6.0
da = 12.0
cement = 375.0
water_cement = 0.4

[material]
preset = "benchmark-2026"
E0 = 60273.0

[test]
kind = "unconfined-compression"
velocity = 5.0
end_time = 0.2
"#;

    #[test]
    fn keys_present_lists_the_written_keys_with_their_lines() {
        let keys = Case::keys_present(GOOD);
        let names: Vec<String> = keys
            .iter()
            .map(|k| format!("{}.{}@{}", k.section, k.key, k.line))
            .collect();
        // GOOD starts with an empty line: `[specimen]` is line 2.
        assert_eq!(
            names,
            [
                "specimen.shape@3",
                "specimen.size@4",
                "mix.d0@7",
                "mix.da@8",
                "mix.cement@9",
                "mix.water_cement@10",
                "material.preset@13",
                "material.E0@14",
                "test.kind@17",
                "test.velocity@18",
                "test.end_time@19",
            ]
        );
        assert!(Case::keys_present("[test\nkind = 1").is_empty());
    }

    #[test]
    fn parses_a_case_with_defaults_and_overrides() {
        let c = Case::from_toml(GOOD, Path::new("c.toml")).unwrap();
        assert_eq!(c.specimen.size, vec![100.0, 100.0, 200.0]);
        assert_eq!(c.mix.as_ref().unwrap().fuller_exponent, 0.5);
        assert_eq!(c.material.overrides.get("e0"), Some(&60273.0));
        assert_eq!(c.test.kind, TestKind::UnconfinedCompression);
        assert_eq!(c.test.platens, CompressionPlatens::Sliding);
        assert_eq!(c.solver.kind, SolverKind::Explicit);
        assert_eq!(c.solver.tangent, NewtonTangent::Consistent);
        assert_eq!(c.output.vtu_encoding, VtuEncoding::Compressed);
        assert_eq!(c.output.dir, PathBuf::from("ldpm-out"));
    }

    #[test]
    fn errors_name_the_key_and_line() {
        let bad = GOOD.replace("kind = \"unconfined-compression\"", "kind = \"squash\"");
        let e = Case::from_toml(&bad, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:17:"), "{e}");
        assert!(e.contains("test.kind = \"squash\""), "{e}");

        let bad = GOOD.replace("velocity = 5.0", "velocity = -5.0");
        let e = Case::from_toml(&bad, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:18:"), "{e}");

        let bad = GOOD.replace("d0 = 6.0", "d0 = \"six\"");
        let e = Case::from_toml(&bad, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.toml:7:"), "{e}");

        let bad = GOOD.replace("[test]", "[test]\nspeed = 3.0");
        let e = Case::from_toml(&bad, Path::new("c.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed"), "{e}");
    }

    fn err(text: &str) -> String {
        Case::from_toml(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string()
    }

    fn line(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.starts_with(needle)).unwrap() + 1
    }

    #[test]
    fn material_keys_are_parameter_names_in_any_case() {
        // The user guide writes `E0`; the parameter is `e0`.
        let c = Case::from_toml(GOOD, Path::new("c.toml")).unwrap();
        assert_eq!(c.material.overrides.get("e0"), Some(&60273.0));
        assert_eq!(c.material.overrides.get("E0"), None);
        // Integers are numbers too.
        let text = GOOD.replace("E0 = 60273.0", "sigma_t = 4");
        let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        assert_eq!(c.material.overrides.get("sigma_t"), Some(&4.0));
    }

    #[test]
    fn unknown_keys_say_so_and_suggest_the_valid_ones() {
        // A misspelled `preset` (a string value) used to read "expected f64".
        let text = GOOD.replace("preset = ", "presett = ");
        let e = err(&text);
        let l = line(&text, "presett");
        assert!(e.starts_with(&format!("c.toml:{l}:")), "{e}");
        assert!(e.contains("unknown key `presett` in [material]"), "{e}");
        assert!(e.contains("did you mean `preset`?"), "{e}");
        assert!(e.contains("sigma_t"), "lists the parameters: {e}");
        let text = GOOD.replace("E0 = 60273.0", "sigma_tt = 4.0");
        let e = err(&text);
        assert!(e.contains("did you mean `sigma_t`?"), "{e}");
        // Out-of-range and non-numeric overrides are refused at their line, before the run.
        let text = GOOD.replace("E0 = 60273.0", "E0 = -1.0");
        let e = err(&text);
        assert!(
            e.starts_with(&format!("c.toml:{}:", line(&text, "E0"))),
            "{e}"
        );
        assert!(e.contains("e0") && e.contains("-1"), "{e}");
        let text = GOOD.replace("E0 = 60273.0", "E0 = \"stiff\"");
        assert!(err(&text).contains("expected a number"));
        let text = GOOD.replace("E0 = 60273.0", "E0 = 1.0\ne0 = 2.0");
        assert!(err(&text).contains("again"));
        let text = GOOD.replace("\"benchmark-2026\"", "\"benchmark-2062\"");
        let e = err(&text);
        assert!(
            e.contains("unknown preset") && e.contains("benchmark-2026"),
            "{e}"
        );
        // Other tables: serde's list of keys, with a hint.
        let text = GOOD.replace("velocity = 5.0", "velocty = 5.0");
        let e = err(&text);
        assert!(
            e.starts_with(&format!("c.toml:{}:", line(&text, "velocty"))),
            "{e}"
        );
        assert!(e.contains("unknown key `velocty`"), "{e}");
        assert!(e.contains("did you mean `velocity`?"), "{e}");
        assert!(e.contains("`end_time`"), "lists the keys: {e}");
    }

    #[test]
    fn sliding_tilting_platens_are_accepted_with_either_solver() {
        // The spherical seat is a rigid tie, which both solvers support.
        for kind in ["quasi-static", "explicit"] {
            let text = GOOD.replace(
                "velocity = 5.0",
                "velocity = 5.0\nplatens = \"sliding-tilting\"",
            ) + &format!("\n[solver]\nkind = \"{kind}\"\n");
            let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
            assert_eq!(c.test.platens, CompressionPlatens::SlidingTilting);
        }
    }

    #[test]
    fn unknown_words_are_refused_at_their_key_and_line() {
        let text = format!(
            "{GOOD}\n[solver]\nkind = \"explicit\"\ntangent = \"secant\"\n\n[output]\n\
             vtu_encoding = \"ascii\"\n"
        )
        .replace("velocity = 5.0", "velocity = 5.0\nplatens = \"bonded\"");
        let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        assert_eq!(c.test.platens, CompressionPlatens::Bonded);
        assert_eq!(c.solver.tangent, NewtonTangent::Secant);
        assert_eq!(c.output.vtu_encoding, VtuEncoding::Ascii);
        for (from, to, message) in [
            (
                "kind = \"unconfined-compression\"",
                "kind = \"squash\"",
                "test.kind = \"squash\": unknown test (expected one of unconfined-compression, \
                 uniaxial-strain, direct-tension, free-vibration, hydrostatic, triaxial, \
                 three-point-bending)",
            ),
            (
                "platens = \"bonded\"",
                "platens = \"glued\"",
                "test.platens = \"glued\": expected sliding, bonded or sliding-tilting",
            ),
            (
                "kind = \"explicit\"",
                "kind = \"implicit\"",
                "solver.kind = \"implicit\": expected explicit or quasi-static",
            ),
            (
                "tangent = \"secant\"",
                "tangent = \"newton\"",
                "solver.tangent = \"newton\": expected consistent, secant or elastic",
            ),
            (
                "vtu_encoding = \"ascii\"",
                "vtu_encoding = \"zip\"",
                "output.vtu_encoding = \"zip\": expected compressed, binary or ascii",
            ),
            // Names are exact.
            (
                "kind = \"explicit\"",
                "kind = \"Explicit\"",
                "solver.kind = \"Explicit\": expected explicit or quasi-static",
            ),
        ] {
            let bad = text.replacen(from, to, 1);
            assert_eq!(err(&bad), format!("c.toml:{}: {message}", line(&bad, to)));
        }
        // A value of the wrong type: serde's message, at the line.
        let bad = text.replace("platens = \"bonded\"", "platens = 3");
        let e = err(&bad);
        assert!(
            e.starts_with(&format!("c.toml:{}:", line(&bad, "platens"))),
            "{e}"
        );
        assert!(e.contains("expected a string"), "{e}");
    }

    #[test]
    fn a_case_serializes_in_the_case_file_form() {
        let text = format!("{GOOD}\n[solver]\nkind = \"quasi-static\"\ntangent = \"elastic\"\n")
            .replace("velocity = 5.0", "velocity = 5.0\nplatens = \"bonded\"");
        let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        let written = toml::to_string(&c).unwrap();
        for line in [
            "kind = \"unconfined-compression\"",
            "platens = \"bonded\"",
            "kind = \"quasi-static\"",
            "tangent = \"elastic\"",
            "vtu_encoding = \"compressed\"",
        ] {
            assert!(written.contains(line), "{line}: {written}");
        }
        assert_eq!(Case::from_toml(&written, Path::new("w.toml")).unwrap(), c);
    }

    #[test]
    fn target_time_step_is_read() {
        let text = format!("{GOOD}\n[solver]\ntarget_time_step = 2e-6\n");
        let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        assert_eq!(c.solver.target_time_step, Some(2e-6));
        let c = Case::from_toml(GOOD, Path::new("c.toml")).unwrap();
        assert_eq!(c.solver.target_time_step, None);
    }

    #[test]
    fn every_check_names_its_key_and_line() {
        let full = format!("{GOOD}\n[solver]\nkind = \"explicit\"\nmass_scaling = 10.0\n");
        for (from, to, key) in [
            (
                "kind = \"unconfined-compression\"",
                "kind = \"squash\"",
                "test.kind",
            ),
            (
                "velocity = 5.0",
                "velocity = 5.0\nplatens = \"glued\"",
                "test.platens",
            ),
            ("velocity = 5.0", "velocity = -5.0", "test.velocity"),
            ("end_time = 0.2", "end_time = 0.0", "test.end_time"),
            (
                "mass_scaling = 10.0",
                "mass_scaling = 0.5",
                "solver.mass_scaling",
            ),
            ("kind = \"explicit\"", "kind = \"implicit\"", "solver.kind"),
            (
                "mass_scaling = 10.0",
                "time_step = \"fast\"",
                "solver.time_step",
            ),
            (
                "mass_scaling = 10.0",
                "increment = -1e-4",
                "solver.increment",
            ),
            (
                "mass_scaling = 10.0",
                "target_time_step = 0.0",
                "solver.target_time_step",
            ),
            (
                "mass_scaling = 10.0",
                "target_time_step = -2e-6",
                "solver.target_time_step",
            ),
            (
                "mass_scaling = 10.0",
                "tangent = \"newton\"",
                "solver.tangent",
            ),
            (
                "mass_scaling = 10.0",
                "mass_scaling = 10.0\n\n[output]\nvtu_encoding = \"zip\"",
                "output.vtu_encoding",
            ),
            ("shape = \"prism\"", "shape = \"sphere\"", "specimen.shape"),
            (
                "size = [100.0, 100.0, 200.0]",
                "size = [100.0, 200.0]",
                "specimen.size",
            ),
            (
                "size = [100.0, 100.0, 200.0]",
                "size = [100.0, 0.0, 200.0]",
                "specimen.size",
            ),
            ("da = 12.0", "da = 4.0", "mix.da"),
            ("cement = 375.0", "cement = -375.0", "mix.cement"),
            (
                "velocity = 5.0",
                "velocity = 5.0\nforce = nan",
                "test.force",
            ),
            (
                "velocity = 5.0",
                "velocity = 5.0\nstop_below_peak = 1.0",
                "test.stop_below_peak",
            ),
            (
                "velocity = 5.0",
                "velocity = 5.0\nstop_below_peak = -0.1",
                "test.stop_below_peak",
            ),
        ] {
            let text = full.replacen(from, to, 1);
            let e = err(&text);
            let needle = to.lines().last().unwrap();
            let l = line(&text, needle);
            assert!(e.starts_with(&format!("c.toml:{l}:")), "{key}: {e}");
            assert!(e.contains(key), "{key}: {e}");
        }
        // The solver's kind is found in [solver], not in [test].
        let text = full.replace("kind = \"explicit\"", "kind = \"implicit\"");
        assert!(line(&text, "kind = \"implicit\"") > line(&text, "kind = \"unconfined"));
        // A missing [mix] points at [specimen]; an unknown key at its own line.
        let no_mix = full.replace("[mix]", "[unused]");
        let e = err(&no_mix);
        assert!(e.contains("unused") || e.contains("[mix]"), "{e}");
        let start = full.find("[mix]").unwrap();
        let end = full.find("[material]").unwrap();
        let no_mix = format!("{}{}", &full[..start], &full[end..]);
        let e = err(&no_mix);
        assert!(
            e.starts_with(&format!("c.toml:{}:", line(&no_mix, "[specimen]"))),
            "{e}"
        );
        assert!(e.contains("[mix]"), "{e}");
        let text = full.replace("[test]", "[test]\nspeed = 3.0");
        let e = err(&text);
        assert!(
            e.starts_with(&format!("c.toml:{}:", line(&text, "speed"))),
            "{e}"
        );
    }

    #[test]
    fn vibration_and_quasi_static_keys_parse() {
        let text = GOOD.replace(
            "end_time = 0.2",
            "end_time = 0.1\nforce = 50.0\nrelease_time = 0.01004\nload_point = [100.0, 100.0, 200.0]\n\
             monitor_point = [40.2, 43.0, 179.9]\nsample_interval = 1e-5\nend_strain = 0.004",
        ) + "\n[solver]\nkind = \"quasi-static\"\nincrement = 1e-4\ntolerance = 1e-7\ntangent = \"secant\"\n";
        let c = Case::from_toml(&text, Path::new("c.toml")).unwrap();
        assert_eq!(c.test.load_point, Some([100.0, 100.0, 200.0]));
        assert_eq!(c.test.release_time, Some(0.01004));
        assert_eq!(c.test.end_strain, Some(0.004));
        assert_eq!(c.solver.increment, Some(1e-4));
        assert_eq!(c.solver.kind, SolverKind::QuasiStatic);
        assert_eq!(c.solver.tangent, NewtonTangent::Secant);
    }

    #[test]
    fn the_benchmark_case_files_parse() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/benchmark2026");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                Case::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                n += 1;
            }
        }
        assert!(n >= 5, "{n} case files");
    }
}
