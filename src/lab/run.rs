//! `ldpm run CASE.toml`: a case file ([`super::case::Case`]) run end to end — mesostructure,
//! law, experiment, solver — with `curve.csv`, `curve.svg`, `summary.json` and ParaView files
//! in the output directory.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::{run_axial, AxialTest, Direction, Platens, TestResult};
use super::case::{Case, TimeStep};
use super::curve;
use crate::error::{Error, Result};
use crate::geometry::FacetNormal;
use crate::law::{Ldpm2011, Ldpm2011Params};
use crate::mesostructure::Mesostructure;
use crate::placement::PlacementOptions;
use crate::psd::MixDesign;
use crate::solver::ExplicitOptions;
use crate::specimen::SpecimenSpec;

/// The default job of `cargo run --release`: unconfined compression of a 50 mm cube of the
/// 2026 benchmark concrete between sliding platens (explicit, mass-scaled), a few minutes on
/// two cores.
pub const DEFAULT_CASE: &str = r#"# ldpm default job: unconfined compression of a 50 mm cube
[specimen]
shape = "prism"
size = [50.0, 50.0, 50.0]

[mix]
d0 = 6.0
da = 12.0
fuller_exponent = 0.5
cement = 375.0
water_cement = 0.4
air = 0.03
seed = 1

[material]
preset = "benchmark-2026"

[test]
kind = "unconfined-compression"
platens = "sliding"
velocity = 2.5
ramp_time = 0.004
end_time = 0.09

[solver]
kind = "explicit"
time_step = "auto"
mass_scaling = 100.0

[output]
dir = "ldpm-out"
vtu_every = 20
"#;

/// `summary.json` of a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunSummary {
    /// Test kind.
    pub test: String,
    /// Largest stress, MPa.
    pub peak_stress: f64,
    /// Strain at the peak.
    pub strain_at_peak: f64,
    /// Secant modulus between 10 % and 40 % of the peak, MPa.
    pub initial_modulus: f64,
    /// Largest |energy-balance error| after the first 10 % of the record.
    pub max_energy_error: f64,
    /// Solver steps.
    pub steps: usize,
    /// Time step, s.
    pub time_step: f64,
    /// Uniform mass-scaling factor.
    pub mass_scaling: f64,
    /// Nodes.
    pub nodes: usize,
    /// Facets.
    pub facets: usize,
    /// Particles of the mesostructure.
    pub particles: usize,
    /// Seed of the mesostructure.
    pub seed: u64,
    /// Wall time of the whole run (generation, solve, files), s.
    pub wall_seconds: f64,
}

/// Files a run wrote.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The summary.
    pub summary: RunSummary,
    /// The test result with its curve.
    pub result: TestResult,
    /// `curve.csv`.
    pub curve_csv: PathBuf,
    /// `curve.svg`.
    pub curve_svg: PathBuf,
    /// `summary.json`.
    pub summary_json: PathBuf,
    /// VTU/PVD files.
    pub vtu_files: Vec<PathBuf>,
    /// `cracks.svg`: the crack map at the end of the run (when the law reports crack openings).
    pub crack_map: Option<PathBuf>,
}

fn spec_of(case: &Case) -> Result<(SpecimenSpec, u64)> {
    let mix = case
        .mix
        .as_ref()
        .ok_or_else(|| Error::Invalid("[mix] is required to generate a specimen".into()))?;
    let spec = SpecimenSpec {
        shape: case.specimen.shape.clone(),
        size: case.specimen.size.clone(),
        mesh: case.specimen.mesh.clone(),
        d0: mix.d0,
        da: mix.da,
        fuller_exponent: mix.fuller_exponent,
        mix: MixDesign::new(mix.cement, mix.water_cement, mix.air)?,
        placement: PlacementOptions::default(),
        density: 2.338e-9,
        normal: FacetNormal::Projected,
    };
    Ok((spec, mix.seed))
}

/// Nominal cross-section normal to z, mm², of a generated specimen.
fn cross_section(spec: &SpecimenSpec) -> Result<f64> {
    let s = &spec.size;
    Ok(match spec.shape.as_str() {
        "prism" | "notched-prism" => s[0] * s[1],
        "cylinder" => std::f64::consts::PI * s[0] * s[0] / 4.0,
        "dogbone" => s[4] * s[2],
        other => {
            return Err(Error::Invalid(format!(
                "no nominal cross-section for shape {other}"
            )))
        }
    })
}

/// Runs a parsed case; `source` (the case text) lets errors in material overrides name their
/// line.
pub fn run_case(case: &Case, source: &str, case_path: &Path) -> Result<RunOutput> {
    let t0 = Instant::now();
    if case.specimen.workbench.is_some() {
        return Err(Error::Invalid(
            "specimen.workbench: running an imported Workbench mesostructure is not supported by `ldpm run` yet".into(),
        ));
    }
    let mut params = Ldpm2011Params::preset(&case.material.preset)
        .map_err(|e| Error::parse(case_path, Case::line_of(source, "preset"), e.to_string()))?;
    for (k, v) in &case.material.overrides {
        params
            .set(k, *v)
            .map_err(|e| Error::parse(case_path, Case::line_of(source, k), e.to_string()))?;
    }
    let (mut spec, seed) = spec_of(case)?;
    spec.density = params.rho;
    let area = cross_section(&spec)?;
    let law = Ldpm2011::new(params)?;
    match case.test.kind.as_str() {
        "hydrostatic" | "triaxial" | "three-point-bending" => {
            return run_pressure_or_bending(case, &spec, seed, law, t0)
        }
        _ => {}
    }
    let (direction, platens) = match case.test.kind.as_str() {
        "unconfined-compression" => (
            Direction::Compression,
            if case.test.platens == "bonded" {
                Platens::Bonded
            } else {
                Platens::Sliding
            },
        ),
        "direct-tension" => (Direction::Tension, Platens::Grips),
        other => {
            return Err(Error::parse(
                case_path,
                Case::line_of(source, "kind"),
                format!("test.kind = \"{other}\" is not available in `ldpm run` yet (available: unconfined-compression, direct-tension, hydrostatic, triaxial, three-point-bending)"),
            ))
        }
    };
    if case.solver.kind != "explicit" {
        return Err(Error::parse(
            case_path,
            Case::line_of(source, "kind"),
            "solver.kind = \"quasi-static\" is not available in `ldpm run` yet",
        ));
    }
    let (meso, _) = Mesostructure::generate(&spec, seed)?;
    let test = AxialTest {
        direction,
        platens,
        velocity: case.test.velocity.unwrap_or(5.0),
        ramp_time: case.test.ramp_time.unwrap_or(0.002),
        end_time: case.test.end_time.unwrap_or(0.2),
        area,
        rows: 1000,
        vtu_every: case.output.vtu_every,
        stop_below_peak_fraction: 0.0,
    };
    let solver = ExplicitOptions {
        dt: match case.solver.time_step {
            TimeStep::Fixed(dt) => Some(dt),
            TimeStep::Auto(_) => None,
        },
        mass_scaling: case.solver.mass_scaling,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let dir = &case.output.dir;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let vtu_dir = dir.join("vtu");
    let result = run_axial(&meso, law, &test, solver, Some(&vtu_dir))?;
    let curve_csv = dir.join("curve.csv");
    curve::write_csv(&curve_csv, &result.curve)?;
    let curve_svg = dir.join("curve.svg");
    curve::write_svg(
        &curve_svg,
        &format!("{} ({})", case.test.kind, case.test.platens),
        &result.curve,
    )?;
    let summary = RunSummary {
        test: case.test.kind.clone(),
        peak_stress: result.summary.peak_stress,
        strain_at_peak: result.summary.strain_at_peak,
        initial_modulus: result.summary.initial_modulus,
        max_energy_error: result.summary.max_energy_error,
        steps: result.steps,
        time_step: result.dt,
        mass_scaling: result.mass_scaling,
        nodes: result.nodes,
        facets: result.facets,
        particles: meso.nodes.n_particles(),
        seed,
        wall_seconds: t0.elapsed().as_secs_f64(),
    };
    let summary_json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Invalid(format!("cannot serialise the summary: {e}")))?;
    std::fs::write(&summary_json, text + "\n").map_err(|e| Error::io(&summary_json, e))?;
    let vtu_files = result.vtu_files.clone();
    // Crack map: normal openings above 20 µm (visible cracks) in the middle fifth of the
    // specimen's depth (y), seen along y.
    let (ylo, yhi) = meso
        .nodes
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y), b.max(p.y))
        });
    let ymid = 0.5 * (ylo + yhi);
    let slab = Some((ymid - 0.1 * (yhi - ylo), ymid + 0.1 * (yhi - ylo)));
    let crack_map = dir.join("cracks.svg");
    crate::io::crackmap::write_crack_map(
        &crack_map,
        &meso.facets,
        &result.final_normal_opening,
        0.02,
        (0, 2),
        slab,
        &case.test.kind,
    )?;
    let crack_map = Some(crack_map);
    Ok(RunOutput {
        summary,
        result,
        curve_csv,
        curve_svg,
        summary_json,
        vtu_files,
        crack_map,
    })
}

/// `hydrostatic` (`test.confinement` = the final pressure, MPa, default 300, reached at
/// `end_time` with a smooth start), `triaxial` (`test.confinement` = σ_c, MPa, over 10 ms + 2 ms
/// hold, then the platen at `velocity` for `end_time`) and `three-point-bending` (a
/// `notched-prism` core on the study's condensed elastic arms, [`super::bending::ElasticArm`],
/// of the core's section; `velocity` after `ramp_time` to `end_time`; `curve.csv` gets a `cmod`
/// column). The curves go into a [`TestResult`] (see each experiment for what `strain` and
/// `stress` hold); no VTU frames, no crack map.
fn run_pressure_or_bending(
    case: &Case,
    spec: &SpecimenSpec,
    seed: u64,
    law: Ldpm2011,
    t0: Instant,
) -> Result<RunOutput> {
    use super::bending::{run_bending_with_arms, BendingTest, ElasticArm};
    use super::hydrostatic::{run_hydrostatic, HydrostaticTest};
    use super::triaxial::{run_triaxial, TriaxialTest};
    if case.solver.kind != "explicit" {
        return Err(Error::Invalid(format!(
            "solver.kind = \"{}\" is not available for {} in `ldpm run` yet",
            case.solver.kind, case.test.kind
        )));
    }
    let (meso, _) = Mesostructure::generate(spec, seed)?;
    let solver = ExplicitOptions {
        dt: match case.solver.time_step {
            TimeStep::Fixed(dt) => Some(dt),
            TimeStep::Auto(_) => None,
        },
        mass_scaling: case.solver.mass_scaling,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let t = &case.test;
    let dir = &case.output.dir;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let curve_csv = dir.join("curve.csv");
    let mut cmod = None;
    let result = match t.kind.as_str() {
        "hydrostatic" => {
            let test = HydrostaticTest::linear(
                t.confinement.unwrap_or(300.0),
                t.end_time.unwrap_or(0.1),
                1000,
            )?;
            let r = run_hydrostatic(&meso, law, &test, solver)?;
            TestResult {
                curve: r.curve,
                summary: r.summary,
                steps: r.steps,
                dt: r.dt,
                mass_scaling: r.mass_scaling,
                nodes: r.nodes,
                facets: r.facets,
                wall_seconds: r.wall_seconds,
                vtu_files: Vec::new(),
                final_fields: Vec::new(),
                final_normal_opening: Vec::new(),
            }
        }
        "triaxial" => {
            let test = TriaxialTest {
                confinement: t.confinement.unwrap_or(0.0),
                confinement_time: 0.01,
                hold_time: 0.002,
                velocity: t.velocity.unwrap_or(20.0),
                ramp_time: t.ramp_time.unwrap_or(0.002),
                end_time: t.end_time.unwrap_or(0.1),
                rows: 1000,
            };
            let r = run_triaxial(&meso, law, &test, solver)?;
            TestResult {
                curve: r.curve,
                summary: r.summary,
                steps: r.steps[0] + r.steps[1],
                dt: r.dt,
                mass_scaling: r.mass_scaling,
                nodes: r.nodes,
                facets: r.facets,
                wall_seconds: r.wall_seconds,
                vtu_files: Vec::new(),
                final_fields: r.final_fields,
                final_normal_opening: Vec::new(),
            }
        }
        _ => {
            if spec.shape != "notched-prism" {
                return Err(Error::param(
                    "specimen.shape",
                    &spec.shape,
                    "three-point-bending needs a notched-prism",
                ));
            }
            let arm = |left: bool| ElasticArm {
                depth: spec.size[1],
                thickness: spec.size[2],
                ..ElasticArm::study(left)
            };
            let test = BendingTest {
                notch_width: spec.size[3],
                velocity: t.velocity.unwrap_or(15.0),
                ramp_time: t.ramp_time.unwrap_or(0.002),
                end_time: t.end_time.unwrap_or(0.1),
                ..BendingTest::benchmark_2026(1126.0)
            };
            let r = run_bending_with_arms(&meso, law, &test, [arm(true), arm(false)], solver)?;
            cmod = Some(r.clone());
            TestResult {
                curve: r.curve,
                summary: r.summary,
                steps: r.steps,
                dt: r.dt,
                mass_scaling: r.mass_scaling,
                nodes: r.nodes,
                facets: r.facets,
                wall_seconds: r.wall_seconds,
                vtu_files: Vec::new(),
                final_fields: r.final_fields,
                final_normal_opening: r.final_normal_opening,
            }
        }
    };
    match &cmod {
        Some(b) => b.write_csv(&curve_csv)?,
        None => curve::write_csv(&curve_csv, &result.curve)?,
    }
    let curve_svg = dir.join("curve.svg");
    curve::write_svg(&curve_svg, &t.kind, &result.curve)?;
    let summary = RunSummary {
        test: t.kind.clone(),
        peak_stress: result.summary.peak_stress,
        strain_at_peak: result.summary.strain_at_peak,
        initial_modulus: result.summary.initial_modulus,
        max_energy_error: result.summary.max_energy_error,
        steps: result.steps,
        time_step: result.dt,
        mass_scaling: result.mass_scaling,
        nodes: result.nodes,
        facets: result.facets,
        particles: meso.nodes.n_particles(),
        seed,
        wall_seconds: t0.elapsed().as_secs_f64(),
    };
    let summary_json = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Invalid(format!("cannot serialise the summary: {e}")))?;
    std::fs::write(&summary_json, text + "\n").map_err(|e| Error::io(&summary_json, e))?;
    Ok(RunOutput {
        summary,
        result,
        curve_csv,
        curve_svg,
        summary_json,
        vtu_files: Vec::new(),
        crack_map: None,
    })
}

/// Reads and runs a case file.
pub fn run_case_file(path: &Path) -> Result<RunOutput> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let case = Case::from_toml(&text, path)?;
    run_case(&case, &text, path)
}
