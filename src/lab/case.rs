//! Case files: one TOML file describes a whole virtual test (specimen, mix, material, test,
//! solver, output). See the user guide for the full key list.
//!
//! Errors name the offending key and its line in the file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// `[specimen]`: the shape and size, a mesh file, or an existing Workbench mesostructure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSection {
    /// `prism | cylinder | dogbone | notched-prism | mesh`.
    #[serde(default = "default_shape")]
    pub shape: String,
    /// Sizes in mm, as for `ldpm generate --size`.
    #[serde(default)]
    pub size: Vec<f64>,
    /// Closed triangle mesh (STL or OBJ) for `shape = "mesh"`.
    #[serde(default)]
    pub mesh: Option<PathBuf>,
    /// `dir/prefix` of an existing Chrono Workbench mesostructure to run instead.
    #[serde(default)]
    pub workbench: Option<PathBuf>,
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
    /// hydrostatic | triaxial | three-point-bending`.
    pub kind: String,
    /// `sliding | bonded` platens (compression tests).
    #[serde(default = "default_platens")]
    pub platens: String,
    /// Velocity of the moving platen or grip, mm/s.
    #[serde(default)]
    pub velocity: Option<f64>,
    /// Duration of the constant-acceleration start, s.
    #[serde(default)]
    pub ramp_time: Option<f64>,
    /// End time, s.
    #[serde(default)]
    pub end_time: Option<f64>,
    /// Confining pressure for triaxial tests, MPa.
    #[serde(default)]
    pub confinement: Option<f64>,
}

fn default_platens() -> String {
    "sliding".into()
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
    /// `explicit | quasi-static`.
    #[serde(default = "default_solver")]
    pub kind: String,
    /// `"auto"` or seconds.
    #[serde(default = "default_dt")]
    pub time_step: TimeStep,
    /// Uniform mass-scaling factor (≥ 1).
    #[serde(default = "default_one")]
    pub mass_scaling: f64,
}

fn default_solver() -> String {
    "explicit".into()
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
            kind: default_solver(),
            time_step: default_dt(),
            mass_scaling: 1.0,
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
}

fn default_dir() -> PathBuf {
    PathBuf::from("ldpm-out")
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection {
            dir: default_dir(),
            vtu_every: 0,
        }
    }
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

/// 1-based line of the first occurrence of `key =` in `text` (0 if not found).
fn line_of_key(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            t.strip_prefix(key)
                .map(|r| r.trim_start().starts_with('='))
                .unwrap_or(false)
        })
        .map(|i| i + 1)
        .unwrap_or(0)
}

impl Case {
    /// Parses a case from TOML text; `path` is used in error messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Case> {
        let case: Case = toml::from_str(text).map_err(|e| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1))
                .unwrap_or(0);
            Error::parse(path, line, e.message().to_string())
        })?;
        case.check(text, path)?;
        Ok(case)
    }

    /// Reads and parses a case file.
    pub fn read(path: &Path) -> Result<Case> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Case::from_toml(&text, path)
    }

    fn check(&self, text: &str, path: &Path) -> Result<()> {
        let bad = |key: &str, msg: String| Err(Error::parse(path, line_of_key(text, key), msg));
        const SHAPES: [&str; 5] = ["prism", "cylinder", "dogbone", "notched-prism", "mesh"];
        if self.specimen.workbench.is_none() {
            if !SHAPES.contains(&self.specimen.shape.as_str()) {
                return bad(
                    "shape",
                    format!(
                        "specimen.shape = \"{}\": unknown shape (expected one of {})",
                        self.specimen.shape,
                        SHAPES.join(", ")
                    ),
                );
            }
            if self.mix.is_none() {
                return Err(Error::parse(
                    path,
                    0,
                    "[mix] is required unless specimen.workbench is given",
                ));
            }
        }
        const KINDS: [&str; 7] = [
            "unconfined-compression",
            "uniaxial-strain",
            "direct-tension",
            "free-vibration",
            "hydrostatic",
            "triaxial",
            "three-point-bending",
        ];
        if !KINDS.contains(&self.test.kind.as_str()) {
            return bad(
                "kind",
                format!(
                    "test.kind = \"{}\": unknown test (expected one of {})",
                    self.test.kind,
                    KINDS.join(", ")
                ),
            );
        }
        if !["sliding", "bonded"].contains(&self.test.platens.as_str()) {
            return bad(
                "platens",
                format!(
                    "test.platens = \"{}\": expected sliding or bonded",
                    self.test.platens
                ),
            );
        }
        if !["explicit", "quasi-static"].contains(&self.solver.kind.as_str()) {
            return bad(
                "kind",
                format!(
                    "solver.kind = \"{}\": expected explicit or quasi-static",
                    self.solver.kind
                ),
            );
        }
        if let TimeStep::Auto(s) = &self.solver.time_step {
            if s != "auto" {
                return bad(
                    "time_step",
                    format!("solver.time_step = \"{s}\": expected \"auto\" or a number of seconds"),
                );
            }
        }
        if let TimeStep::Fixed(dt) = self.solver.time_step {
            if !(dt.is_finite() && dt > 0.0) {
                return bad("time_step", format!("solver.time_step = {dt}: must be > 0"));
            }
        }
        if !(self.solver.mass_scaling.is_finite() && self.solver.mass_scaling >= 1.0) {
            return bad(
                "mass_scaling",
                format!(
                    "solver.mass_scaling = {}: must be >= 1",
                    self.solver.mass_scaling
                ),
            );
        }
        for (key, v) in [
            ("velocity", self.test.velocity),
            ("ramp_time", self.test.ramp_time),
            ("end_time", self.test.end_time),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v > 0.0) {
                    return bad(key, format!("test.{key} = {v}: must be > 0"));
                }
            }
        }
        Ok(())
    }

    /// Line (1-based) of a key in the original text, for callers that validate further
    /// (e.g. material overrides); 0 if not found.
    pub fn line_of(text: &str, key: &str) -> usize {
        line_of_key(text, key)
    }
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
    fn parses_a_case_with_defaults_and_overrides() {
        let c = Case::from_toml(GOOD, Path::new("c.toml")).unwrap();
        assert_eq!(c.specimen.size, vec![100.0, 100.0, 200.0]);
        assert_eq!(c.mix.as_ref().unwrap().fuller_exponent, 0.5);
        assert_eq!(c.material.overrides.get("E0"), Some(&60273.0));
        assert_eq!(c.test.platens, "sliding");
        assert_eq!(c.solver.kind, "explicit");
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
}
