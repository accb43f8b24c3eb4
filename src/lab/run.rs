//! `ldpm run CASE.toml`: a case file ([`super::case::Case`]) run end to end — mesostructure,
//! law, experiment, solver — with `curve.csv`, `curve.svg`, `summary.json` and ParaView files
//! in the output directory.
//!
//! [`run_case`] prepares a [`RunSetup`] (parsed case, material parameters, generated
//! mesostructure, output directory) and dispatches on `test.kind` and `solver.kind` (a
//! [`TestKind`] and a [`SolverKind`]) through [`runner`]: one match arm per kind and solver,
//! each naming one `run_<kind>` function that returns a [`RunOutput`], or none. A new
//! experiment is one function, one [`TestKind`] variant and its arms (the exhaustive matches on
//! the kind, here and in [`super::estimate`] and [`super::warnings`], list them).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::axial::{
    axial_boundary_conditions, model_from_mesostructure, run_axial_with, AxialTest, Direction,
    Platens, TestResult,
};
use super::case::{Case, SolverKind, TestKind, TimeStep};
use super::confined::{run_uniaxial_strain_observed, LateralConfinement, UniaxialStrainTest};
use super::curve::{self, CurveRow, CurveSummary};
use super::solve::{QuasiStaticRun, TestSolver};
use super::vibration::{run_free_vibration_with, FreeVibrationResult, FreeVibrationTest};
use crate::domain::Shape;
use crate::error::{Error, Result};
use crate::geometry::FacetNormal;
use crate::law::{Elastic, FacetLaw, Ldpm2011, Ldpm2011Params};
use crate::math::Vec6;
use crate::mechanics::{resultant, History, Model, Prescribed};
use crate::mesostructure::Mesostructure;
use crate::placement::{GenerationReport, PlacementOptions};
use crate::psd::MixDesign;
use crate::solver::quasi_static::{Control, QuasiStatic, QuasiStaticOptions};
use crate::solver::{
    Energy, ExplicitOptions, Progress, ProgressReport, StepCheck, StepContext, VtuSeries,
};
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

/// Numbers of a stress–strain test in `summary.json`.
pub type CurveNumbers = CurveSummary;

/// Numbers of a free-vibration run in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VibrationNumbers {
    /// First (bending) frequency, Hz.
    pub first_frequency_hz: f64,
    /// The same on the mass-scaled clock, Hz.
    pub first_frequency_scaled_hz: f64,
    /// Natural resolution of the spectrum, Hz.
    pub frequency_resolution_hz: f64,
    /// x displacement of the monitored node at the end of the ramp, mm.
    pub deflection_at_release: f64,
    /// Largest |energy-balance error| after the first 10 % of the record.
    pub max_energy_error: f64,
    /// Largest relative drift of `E_kin + E_elastic` during free vibration.
    pub max_energy_drift: f64,
    /// Id of the monitored node.
    pub monitor_node: usize,
    /// Id of the loaded node.
    pub load_node: usize,
}

/// Numbers of a quasi-static run in `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QuasiStaticNumbers {
    /// Newton iterations in total.
    pub newton_iterations: usize,
    /// Increment cuts in total.
    pub cuts: usize,
    /// Platen strain reached.
    pub final_strain: f64,
    /// Why the run ended before `end_strain` (the last step that did not converge), if it did.
    pub stopped: Option<String>,
}

/// `summary.json` of a run. The numbers that only some tests have are flattened in (and
/// absent from the file when they do not apply).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunSummary {
    /// Test kind (written as its name, `"unconfined-compression"`, ...).
    pub test: TestKind,
    /// Peak, strain at peak, initial modulus, energy error (stress–strain tests).
    #[serde(flatten)]
    pub curve: Option<CurveNumbers>,
    /// First frequency and deflection (free vibration).
    #[serde(flatten)]
    pub vibration: Option<VibrationNumbers>,
    /// Solver steps (explicit time steps or converged quasi-static load steps).
    pub steps: usize,
    /// Time step, s (explicit runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_step: Option<f64>,
    /// Uniform mass-scaling factor (explicit runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_scaling: Option<f64>,
    /// Selective mass scaling (`[solver] target_time_step`): the target step, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_time_step: Option<f64>,
    /// Selective mass scaling: added translational mass over the model's total (nodes and
    /// rigid-tie bodies), where the test reports it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub added_mass_fraction: Option<f64>,
    /// Selective mass scaling: nodes whose mass was raised, where the test reports it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scaled_nodes: Option<usize>,
    /// Nodes.
    pub nodes: usize,
    /// Facets.
    pub facets: usize,
    /// Particles of the mesostructure.
    pub particles: usize,
    /// Distance of the closest pair of nodes of the mesostructure, mm (docs/meshing.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_node_distance: Option<f64>,
    /// Surface nodes added by boundary recovery (absent for an imported mesostructure).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovery_added_nodes: Option<usize>,
    /// Stable explicit step of the mesostructure at physical mass with the case's material,
    /// s: 0.85 × the Gershgorin bound 2/ω_max (formulation §7.1), unconstrained, no mass
    /// scaling — what `time_step = "auto"` gives with `mass_scaling = 1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stable_time_step: Option<f64>,
    /// Particles the placement skipped (`[mix] skip_unplaced = true`); absent when none were.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skipped_particles: Option<usize>,
    /// Volume of the skipped particles, mm³ (with `skipped_particles`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skipped_volume: Option<f64>,
    /// Aggregate volume the mix called for (V_a0 of formulation §1.2), mm³ (with
    /// `skipped_particles`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_aggregate_volume: Option<f64>,
    /// Seed of the mesostructure.
    pub seed: u64,
    /// Wall time of the whole run (generation, solve, files), s.
    pub wall_seconds: f64,
    /// Newton statistics (quasi-static runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quasi_static: Option<QuasiStaticNumbers>,
    /// The run ended here because the load fell below `[test] stop_below_peak` × its peak:
    /// the time of the last curve row, s (quasi-static: its step number, the curve's time
    /// column). Absent when the run went to its end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_below_peak_at: Option<f64>,
    /// How the run ended: `"completed"`, `"interrupted"` (stopped on request, e.g. SIGINT or
    /// SIGTERM: the files hold the run up to `steps`), `"diverged"` (the solver's blow-up
    /// guard stopped it, see `error`), `"failed"` (another error, see `error`), or
    /// `"running"` (written when the solve starts: a run killed outright leaves it).
    #[serde(default = "completed")]
    pub status: String,
    /// The error that ended the run (`status` diverged or failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Warnings of the run (as printed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

fn completed() -> String {
    "completed".into()
}

/// What a run computed.
#[derive(Clone, Debug)]
pub enum RunResult {
    /// A stress–strain test (compression, tension, uniaxial strain).
    Curve(TestResult),
    /// A free-vibration run.
    Vibration(FreeVibrationResult),
}

impl RunResult {
    /// The stress–strain curve (empty for a free-vibration run).
    pub fn curve(&self) -> &[CurveRow] {
        match self {
            RunResult::Curve(r) => &r.curve,
            RunResult::Vibration(_) => &[],
        }
    }
}

/// Files a run wrote.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The summary.
    pub summary: RunSummary,
    /// The result.
    pub result: RunResult,
    /// `curve.csv`.
    pub curve_csv: PathBuf,
    /// `curve.svg`.
    pub curve_svg: PathBuf,
    /// `summary.json`.
    pub summary_json: PathBuf,
    /// VTU files and, last, their PVD collection.
    pub vtu_files: Vec<PathBuf>,
    /// `cracks.svg`: the crack map at the end of the run (when the law reports crack openings).
    pub crack_map: Option<PathBuf>,
    /// Non-fatal notes (e.g. a quasi-static run that stopped before its end strain).
    pub warnings: Vec<String>,
}

/// A progress sink: receives [`ProgressReport`]s at most every few hundred ms.
pub type ProgressSink<'a> = &'a mut (dyn FnMut(&ProgressReport) + 'a);

/// A progress observer for a run to `end` on the solver's clock (s), or none without a sink.
pub fn progress_for<'p>(
    sink: Option<ProgressSink<'p>>,
    end: f64,
) -> Result<Option<Progress<ProgressSink<'p>>>> {
    sink.map(|p| Progress::new(end, PROGRESS_MS, p)).transpose()
}

/// Everything a `run_<kind>` function needs, prepared by [`run_case_with`] (the progress sink
/// is passed beside it).
pub struct RunSetup<'a> {
    /// The parsed case.
    pub case: &'a Case,
    /// Its text (for line numbers in errors).
    pub source: &'a str,
    /// Its path (for errors).
    pub path: &'a Path,
    /// Material parameters: the preset with the overrides applied.
    pub params: Ldpm2011Params,
    /// The generation spec of the specimen. For an imported mesostructure (`specimen.workbench`)
    /// only `shape`, `d0`, `density` and `normal` describe it; the mix fields are the
    /// `[mix]` given or the benchmark mix, unused.
    pub spec: SpecimenSpec,
    /// Seed of the mesostructure (`[mix] seed`; 0 for an imported one without `[mix]`).
    pub seed: u64,
    /// The generated (or imported, `specimen.workbench`) mesostructure.
    pub meso: Mesostructure,
    /// What the placement produced (particles, volumes, skipped particles); `None` for an
    /// imported mesostructure.
    pub generation: Option<GenerationReport>,
    /// Surface nodes added by boundary recovery (docs/meshing.md); `None` for an imported
    /// mesostructure.
    pub recovery_added_nodes: Option<usize>,
    /// Output directory (created).
    pub dir: PathBuf,
    /// Start of the run (for `wall_seconds`).
    pub started: Instant,
    /// Stop request ([`RunControl::stop`]).
    pub stop: Option<Arc<AtomicBool>>,
    /// Checkpoint interval, s of wall time ([`RunControl::checkpoint_every`]).
    pub checkpoint_every: Option<f64>,
    /// The checkpoint (JSON) a resumed quasi-static run continues from (explicit runs get
    /// theirs through [`crate::solver::explicit::resume_from`]).
    pub quasi_static_resume: Option<String>,
    /// `min_node_distance` and `stable_time_step` of [`RunSetup::summary`], computed once (a
    /// nearest-pair search and a model build).
    measured: std::cell::OnceCell<(Option<f64>, Option<f64>)>,
}

/// Whether the stop request `stop` ([`RunControl::stop`]) is set.
fn stop_set(stop: &Option<Arc<AtomicBool>>) -> bool {
    stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed))
}

/// How a case is driven beyond its file (what `ldpm run`'s flags set).
#[derive(Clone, Default)]
pub struct RunControl {
    /// Replace the files of an earlier run in the output directory (as `[output] overwrite =
    /// true`); without it a directory holding a run's files is refused.
    pub overwrite: bool,
    /// Stop request: set it (e.g. from a SIGINT/SIGTERM handler) and the run stops after the
    /// current step, writes its files so far and reports `status = "interrupted"`.
    pub stop: Option<Arc<AtomicBool>>,
    /// Called as each phase of the specimen's generation starts and once at its end
    /// ([`Mesostructure::generate_with_progress`]); not called for an imported mesostructure.
    pub phases: Option<PhaseSink>,
    /// Write `checkpoint.json` into the output directory at most this often, s of wall time
    /// (every kind of `ldpm run`, explicit and quasi-static).
    pub checkpoint_every: Option<f64>,
    /// Continue the run from the `checkpoint.json` of its output directory: `curve.csv`,
    /// `summary.json`, the plots and the VTU frames come out as those of the uninterrupted run
    /// (`summary.json` but for `wall_seconds`).
    pub resume: bool,
}

/// A receiver of the generation phases of a run ([`RunControl::phases`]).
pub type PhaseSink = Arc<dyn Fn(&crate::specimen::PhaseReport) + Send + Sync>;

impl std::fmt::Debug for RunControl {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunControl")
            .field("overwrite", &self.overwrite)
            .field("stop", &self.stop)
            .field("phases", &self.phases.as_ref().map(|_| "Fn(&PhaseReport)"))
            .field("checkpoint_every", &self.checkpoint_every)
            .field("resume", &self.resume)
            .finish()
    }
}

/// The files a run writes into its output directory (`vtu` is a directory); what
/// [`RunControl::overwrite`] removes.
pub const RUN_FILES: [&str; 7] = [
    "summary.json",
    "checkpoint.json",
    "curve.csv",
    "curve.svg",
    "cracks.svg",
    "spectrum.csv",
    "vtu",
];

/// The observer a `run_<kind>` function gives its solver: progress reports and the stop
/// request of [`RunControl::stop`].
pub struct RunObserver<'p> {
    progress: Option<Progress<ProgressSink<'p>>>,
    stop: Option<Arc<AtomicBool>>,
    /// Checkpoint interval (s), last checkpoint, `checkpoint.json`.
    checkpoint: Option<(f64, Instant, PathBuf)>,
}

/// Writes `checkpoint.json` (via a temporary file and a rename, so that a kill leaves the last
/// complete one): the step the run continues at, the length of the flushed `curve.csv` and
/// the solver's checkpoint.
fn write_checkpoint(path: &Path, step: usize, json: &str) -> std::io::Result<()> {
    // `None` for a test that writes its curve at the end (free vibration: its checkpoint
    // carries its rows).
    let curve_bytes = curve::flush_live();
    let text = serde_json::json!({
        "step": step,
        "curve_bytes": curve_bytes,
        "state": json,
    })
    .to_string();
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, path)
}

impl<L: crate::law::FacetLaw> crate::solver::Observer<L> for RunObserver<'_> {
    fn on_start(&mut self, ctx: &StepContext<'_, L>) {
        self.progress.on_start(ctx)
    }
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.progress.on_step(ctx)
    }
    fn should_stop(&mut self, ctx: &StepContext<'_, L>) -> bool {
        self.progress.should_stop(ctx) || stop_set(&self.stop)
    }
    fn on_finish(&mut self, ctx: &StepContext<'_, L>) {
        self.progress.on_finish(ctx)
    }
    fn wants_checkpoint(&mut self, _ctx: &StepContext<'_, L>) -> bool {
        self.checkpoint
            .as_ref()
            .is_some_and(|(every, last, _)| last.elapsed().as_secs_f64() >= *every)
    }
    fn on_checkpoint(&mut self, step: usize, json: &str) {
        if let Some((_, last, path)) = self.checkpoint.as_mut() {
            // A failed write leaves the previous checkpoint; the run goes on.
            let _ = write_checkpoint(path, step, json);
            *last = Instant::now();
        }
    }
}

/// Progress reports at most this often, ms.
const PROGRESS_MS: u64 = 200;

impl RunSetup<'_> {
    /// The observer of a solve to `end` on the solver's clock (s): progress reports to `sink`
    /// and the stop request.
    pub fn observer<'p>(
        &self,
        sink: Option<ProgressSink<'p>>,
        end: f64,
    ) -> Result<RunObserver<'p>> {
        Ok(RunObserver {
            progress: progress_for(sink, end)?,
            stop: self.stop.clone(),
            checkpoint: self
                .checkpoint_every
                .map(|every| (every, Instant::now(), self.dir.join("checkpoint.json"))),
        })
    }

    /// Whether a stop was requested ([`RunControl::stop`]).
    pub fn stop_requested(&self) -> bool {
        stop_set(&self.stop)
    }

    /// A parse error at `section.key` of the case file.
    pub fn error(&self, section: &str, key: &str, msg: impl Into<String>) -> Error {
        Error::parse(self.path, Case::line_in(self.source, section, key), msg)
    }

    /// Points an [`Error::InvalidParameter`] into the case file when its name is a key of
    /// `section` (`section.name`); other errors are returned as they are.
    pub fn locate(&self, section: &str, e: Error) -> Error {
        if let Error::InvalidParameter {
            name,
            value,
            reason,
        } = &e
        {
            // The solver's fixed step is `[solver] time_step` in a case.
            if name == "dt" {
                if let Some(line) = Case::key_line(self.source, "solver", "time_step") {
                    return Error::parse(
                        self.path,
                        line,
                        format!(
                            "solver.time_step = {value}: {reason}; use time_step = \"auto\", \
                             or set solver.force_time_step = true to run it anyway"
                        ),
                    );
                }
            }
            if let Some(line) = Case::key_line(self.source, section, name) {
                return Error::parse(
                    self.path,
                    line,
                    format!("{section}.{name} = {value}: {reason}"),
                );
            }
        }
        e
    }

    /// The LDPM law of the material parameters.
    pub fn law(&self) -> Result<Ldpm2011> {
        Ldpm2011::new(self.params).map_err(|e| self.locate("material", e))
    }

    /// Explicit-solver options from `[solver]`.
    pub fn explicit_options(&self) -> ExplicitOptions {
        ExplicitOptions {
            dt: match self.case.solver.time_step {
                TimeStep::Fixed(dt) => Some(dt),
                TimeStep::Auto(_) => None,
            },
            mass_scaling: self.case.solver.mass_scaling,
            target_time_step: self.case.solver.target_time_step,
            energy_every: 10,
            step_check: if self.case.solver.force_time_step {
                StepCheck::Off
            } else {
                StepCheck::Estimate
            },
            ..ExplicitOptions::default()
        }
    }

    /// The quasi-static Newton options of `[solver]` (`tangent`, `tolerance`).
    pub fn quasi_static_options(&self) -> QuasiStaticOptions {
        QuasiStaticOptions {
            tangent: self.case.solver.tangent,
            residual_tolerance: self.case.solver.tolerance.unwrap_or(1e-6),
            damping: self.case.solver.damping.unwrap_or(0.0),
            ..QuasiStaticOptions::default()
        }
    }

    /// The solver of `[solver]` for a test that ends at `end_time` (s): the explicit options,
    /// or the quasi-static solver whose first load step is `solver.increment` × `end_time`
    /// (default 0.01 × `end_time`) of pseudo-time.
    pub fn test_solver(&self, end_time: f64) -> Result<TestSolver> {
        match self.case.solver.kind {
            SolverKind::Explicit => Ok(TestSolver::Explicit(self.explicit_options())),
            SolverKind::QuasiStatic => {
                let f = self.case.solver.increment.unwrap_or(0.01);
                if !(f.is_finite() && f > 0.0 && f <= 1.0) {
                    return Err(self.error(
                        "solver",
                        "increment",
                        format!(
                            "solver.increment = {f}: for test.kind = \"{}\" the first load step \
                             is a fraction of the end time, in (0, 1]",
                            self.case.test.kind
                        ),
                    ));
                }
                Ok(TestSolver::QuasiStatic(QuasiStaticRun {
                    options: self.quasi_static_options(),
                    increment: f * end_time,
                    follow: super::solve::Follow::Time,
                }))
            }
        }
    }

    /// Whether `[solver] kind = "quasi-static"`.
    pub fn quasi_static(&self) -> bool {
        match self.case.solver.kind {
            SolverKind::Explicit => false,
            SolverKind::QuasiStatic => true,
        }
    }

    /// The placement report when the placement skipped particles.
    fn skipped(&self) -> Option<&GenerationReport> {
        self.generation.as_ref().filter(|g| g.skipped > 0)
    }

    /// The stable step at physical mass with the case's law (see
    /// [`RunSummary::stable_time_step`]); `None` if the law or the model cannot be built.
    fn physical_stable_time_step(&self) -> Option<f64> {
        let law = self.law().ok()?;
        let model = crate::lab::axial::model_from_mesostructure(&self.meso, law).ok()?;
        crate::solver::timestep::stable_time_step(&model, 0.85).ok()
    }

    /// The nearest pair of nodes (mm) and [`Self::physical_stable_time_step`] (s), once.
    fn measured(&self) -> (Option<f64>, Option<f64>) {
        *self.measured.get_or_init(|| {
            let d = crate::geometry::quality::min_node_distance(&self.meso.nodes.positions)
                .map(|(d, _, _)| d);
            (d, self.physical_stable_time_step())
        })
    }

    /// Common summary fields of a run with `steps`.
    fn summary(&self, steps: usize, nodes: usize, facets: usize) -> RunSummary {
        RunSummary {
            test: self.case.test.kind,
            curve: None,
            vibration: None,
            steps,
            time_step: None,
            mass_scaling: None,
            target_time_step: None,
            added_mass_fraction: None,
            scaled_nodes: None,
            nodes,
            facets,
            particles: self.meso.nodes.n_particles(),
            min_node_distance: self.measured().0,
            recovery_added_nodes: self.recovery_added_nodes,
            stable_time_step: self.measured().1,
            skipped_particles: self.skipped().map(|g| g.skipped),
            skipped_volume: self.skipped().map(|g| g.skipped_volume),
            target_aggregate_volume: self.skipped().map(|g| g.target_aggregate_volume),
            seed: self.seed,
            wall_seconds: 0.0,
            quasi_static: None,
            stopped_below_peak_at: None,
            status: completed(),
            error: None,
            warnings: Vec::new(),
        }
    }
}

fn spec_of(case: &Case, source: &str, path: &Path) -> Result<(SpecimenSpec, u64)> {
    let mix = case.mix.as_ref().ok_or_else(|| {
        Error::parse(
            path,
            Case::line_in(source, "specimen", "[mix]"),
            "[mix] is required to generate a specimen",
        )
    })?;
    let spec = SpecimenSpec {
        shape: case.specimen_shape(source, path)?,
        d0: mix.d0,
        da: mix.da,
        fuller_exponent: mix.fuller_exponent,
        mix: MixDesign::new(mix.cement, mix.water_cement, mix.air).map_err(|e| match &e {
            Error::InvalidParameter { name, .. } => {
                let key = match name.as_str() {
                    n if n.contains("water") => "water_cement",
                    n if n.contains("air") => "air",
                    _ => "cement",
                };
                Error::parse(path, Case::line_in(source, "mix", key), format!("mix: {e}"))
            }
            _ => e,
        })?,
        placement: PlacementOptions {
            gap_coefficient: mix.gap,
            surface_spacing: mix.surface_spacing,
            skip_on_failure: mix.skip_unplaced,
            conform_volume: mix.conform_volume,
            ..PlacementOptions::default()
        },
        density: 2.338e-9,
        normal: FacetNormal::Projected,
    };
    Ok((spec, mix.seed))
}

/// Reads the Workbench mesostructure `wb` (`dir/prefix`) of `specimen.workbench` with the d0 of
/// `specimen.d0` or `[mix] d0` and density `rho` (t/mm³), validates the mesh
/// ([`crate::io::workbench::validate_mesh`]) and checks that it is the declared
/// `specimen.shape` and `specimen.size` (extent and volume, [`check_imported_shape`]).
fn import_workbench(
    case: &Case,
    source: &str,
    path: &Path,
    wb: &Path,
    rho: f64,
) -> Result<(Mesostructure, SpecimenSpec)> {
    let at =
        |key: &str, msg: String| Error::parse(path, Case::line_in(source, "specimen", key), msg);
    let d0 = case
        .specimen
        .d0
        .or(case.mix.as_ref().map(|m| m.d0))
        .ok_or_else(|| {
            at(
                "workbench",
                "specimen.workbench needs specimen.d0 or [mix] d0".into(),
            )
        })?;
    let dir = match wb.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let prefix = wb.file_name().and_then(|p| p.to_str()).ok_or_else(|| {
        at(
            "workbench",
            format!("specimen.workbench = {}: no prefix", wb.display()),
        )
    })?;
    let meso = Mesostructure::read_workbench(&dir, prefix, d0, FacetNormal::Projected, rho)
        .map_err(|e| match e {
            Error::InvalidParameter {
                name,
                value,
                reason,
            } if name == "d0" => {
                let (section, key) = if case.specimen.d0.is_some() {
                    ("specimen", "d0")
                } else {
                    ("mix", "d0")
                };
                Error::parse(
                    path,
                    Case::line_in(source, section, key),
                    format!(
                        "{section}.d0 = {value} mm does not fit the imported mesostructure {}: \
                         {reason}",
                        wb.display()
                    ),
                )
            }
            e => e,
        })?;
    let mut spec = match &case.mix {
        Some(_) => spec_of(case, source, path)?.0,
        None => SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0)?,
    };
    spec.shape = case.specimen_shape(source, path)?;
    spec.d0 = d0;
    spec.density = rho;
    check_imported_shape(&meso, &spec, case, wb).map_err(|m| at("size", m))?;
    Ok((meso, spec))
}

/// Checks that an imported mesostructure is the specimen `spec` declares (shape and size):
/// the nodes' extent against the shape's bounding box and the mesh volume Σ|V_tet| against the
/// shape's volume. Both allow for the faceting of curved surfaces: nodes spaced `h` (mm;
/// `[mix] surface_spacing`, else 2·d0, the top of the Workbench range) on an arc of radius `r`
/// miss its extreme by up to `h²/(8r)` per side (so `h²/r` allows gaps of up to 2h), and the
/// chords cut off `g²/(12r)` of area per unit length for gaps `g` (so `A·h²/(3r)` of volume
/// for a curved area `A`, gaps up to 2h). Planar faces are matched to 1e-3. The message is
/// the reason, for the `specimen.size` line.
fn check_imported_shape(
    meso: &Mesostructure,
    spec: &SpecimenSpec,
    case: &Case,
    wb: &Path,
) -> std::result::Result<(), String> {
    let size_of = |e: Error| format!("specimen.size = {:?}: {e}", spec.shape.sizes());
    let dom = spec.shape.domain().map_err(size_of)?;
    let h = case
        .mix
        .as_ref()
        .and_then(|m| m.surface_spacing)
        .unwrap_or(2.0 * spec.d0);
    let (lo, hi) = dom.aabb();
    let expected = hi - lo;
    let (nlo, nhi) = crate::math::bounding_box(&meso.nodes.positions);
    let ext = nhi - nlo;
    let v = dom.volume();
    let rel = 1e-3;
    // Allowances below (and above) of each extent, and of the volume.
    let allow = spec.shape.faceting_allowance(h).map_err(size_of)?;
    let (ext_below, vol_below, vol_above) =
        (allow.extent_below, allow.volume_below, allow.volume_above);
    let size_text = format!(
        "specimen.size = {:?} ({})",
        spec.shape.sizes(),
        spec.shape.name()
    );
    for k in 0..3 {
        let (e, x) = (expected[k], ext[k]);
        if x > e * (1.0 + rel) || x < e * (1.0 - rel) - ext_below[k] {
            return Err(format!(
                "{size_text} does not match the extent of the imported mesostructure {}: \
                 [{}, {}, {}] mm, expected [{}, {}, {}] mm (allowing {:.3} mm for the \
                 faceting of curved faces and {rel:e} relative)",
                wb.display(),
                ext[0],
                ext[1],
                ext[2],
                expected[0],
                expected[1],
                expected[2],
                ext_below[k]
            ));
        }
    }
    let vm = meso.tet_volume_sum();
    if vm > v * (1.0 + rel) + vol_above || vm < v * (1.0 - rel) - vol_below {
        return Err(format!(
            "{size_text} does not match the imported mesostructure {}: its tets fill \
             Σ|V_tet| = {vm:.1} mm³, a {} of this size is {v:.1} mm³ (allowed {:.1} to {:.1} \
             mm³ for the faceting of its surface); check specimen.shape and specimen.size \
             (the stress is the force over the declared shape's cross-section), or the mesh \
             has missing or overlapping tets",
            wb.display(),
            spec.shape.name(),
            v * (1.0 - rel) - vol_below,
            v * (1.0 + rel) + vol_above
        ));
    }
    Ok(())
}

/// Runs a parsed case; `source` (the case text) lets errors name their line. The files of an
/// earlier run in the output directory are replaced (see [`run_case_controlled`]).
pub fn run_case(case: &Case, source: &str, case_path: &Path) -> Result<RunOutput> {
    run_case_with(case, source, case_path, None)
}

/// [`run_case`] with a progress sink (e.g. a terminal bar): it receives a report at most every
/// 200 ms and one at the end of the solve. The files of an earlier run in the output directory
/// are replaced (`ldpm run` refuses them unless `--overwrite`: [`run_case_controlled`]).
pub fn run_case_with(
    case: &Case,
    source: &str,
    case_path: &Path,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    let control = RunControl {
        overwrite: true,
        ..RunControl::default()
    };
    run_case_controlled(case, source, case_path, progress, &control)
}

/// [`run_case_with`] with the controls of `ldpm run` ([`RunControl`]: overwrite, stop
/// request). The curve rows are streamed to `curve.csv` as they are recorded; `summary.json`
/// is written when the solve starts (`status = "running"`) and again at its end, also when
/// it stops on an error (`"diverged"`, `"failed"`, with the error) or on request
/// (`"interrupted"`).
pub fn run_case_controlled(
    case: &Case,
    source: &str,
    case_path: &Path,
    progress: Option<ProgressSink<'_>>,
    control: &RunControl,
) -> Result<RunOutput> {
    let started = Instant::now();
    let params = case.material_params(source, case_path)?;
    // Kinds and solvers are checked before the (long) generation.
    let kind = case.test.kind;
    let solver = case.solver.kind;
    let qs = match solver {
        SolverKind::Explicit => false,
        SolverKind::QuasiStatic => true,
    };
    let at = |section: &str, key: &str, msg: String| {
        Error::parse(case_path, Case::line_in(source, section, key), msg)
    };
    let available = |solver: SolverKind| {
        TestKind::ALL
            .into_iter()
            .filter(|&k| runner(k, solver).is_some())
            .map(TestKind::name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(run_kind) = runner(kind, solver) else {
        let explicit = runner(kind, SolverKind::Explicit).is_some();
        return Err(match (solver, explicit) {
            (SolverKind::QuasiStatic, true) => at(
                "solver",
                "kind",
                format!(
                    "solver.kind = \"quasi-static\" is not available for test.kind = \"{kind}\" \
                     (quasi-static: {})",
                    available(SolverKind::QuasiStatic)
                ),
            ),
            (SolverKind::QuasiStatic, false) | (SolverKind::Explicit, _) => at(
                "test",
                "kind",
                format!(
                    "test.kind = \"{kind}\" is not available in `ldpm run` yet (available: {})",
                    available(SolverKind::Explicit)
                ),
            ),
        });
    };
    let shape = case.specimen_shape(source, case_path)?;
    if kind == TestKind::UniaxialStrain && !matches!(shape, Shape::Cylinder { .. }) {
        return Err(at(
            "specimen",
            "shape",
            format!(
                "test.kind = \"uniaxial-strain\" needs specimen.shape = \"cylinder\" (got \"{}\")",
                shape.name()
            ),
        ));
    }
    let (meso, spec, seed, generation) = match &case.specimen.workbench {
        None => {
            let (mut spec, seed) = spec_of(case, source, case_path)?;
            spec.density = params.rho;
            let (meso, gen) = match &control.phases {
                Some(sink) => Mesostructure::generate_with_progress(&spec, seed, &mut |r| sink(r))?,
                None => Mesostructure::generate(&spec, seed)?,
            };
            let added = gen.recovery_added_nodes;
            (meso, spec, seed, Some((gen.generation, added)))
        }
        Some(wb) => {
            let (meso, spec) = import_workbench(case, source, case_path, wb, params.rho)?;
            (meso, spec, case.mix.as_ref().map_or(0, |m| m.seed), None)
        }
    };
    let (generation, recovery_added_nodes) = match generation {
        Some((g, a)) => (Some(g), Some(a)),
        None => (None, None),
    };
    let dir = case.output.dir.clone();
    let resume = if control.resume {
        Some(read_resume(&dir, case)?)
    } else {
        prepare_output_dir(
            &dir,
            case.output.overwrite || control.overwrite,
            case_path,
            Case::line_in(source, "output", "dir"),
        )?;
        None
    };
    if let Some(every) = control.checkpoint_every {
        if !(every.is_finite() && every >= 0.0) {
            return Err(Error::param(
                "checkpoint_every",
                every,
                "must be finite and >= 0 s",
            ));
        }
    }
    // Checkpoints of quasi-static runs: the load-step loop of compression and tension keeps
    // them; the other kinds' quasi-static runs have none yet, so asking is an error, not a run
    // that silently starts again.
    if qs
        && !matches!(
            kind,
            TestKind::UnconfinedCompression | TestKind::DirectTension
        )
        && (control.checkpoint_every.is_some_and(|e| e > 0.0) || resume.is_some())
    {
        return Err(Error::Invalid(format!(
            "checkpoints and --resume of quasi-static runs are available for \
             unconfined-compression and direct-tension; a quasi-static {kind} run has none: run \
             it without --checkpoint-every or with solver.kind = \"explicit\""
        )));
    }
    let setup = RunSetup {
        case,
        source,
        path: case_path,
        params,
        spec,
        seed,
        meso,
        generation,
        recovery_added_nodes,
        dir,
        started,
        stop: control.stop.clone(),
        checkpoint_every: control.checkpoint_every,
        quasi_static_resume: match &resume {
            Some((_, _, state)) if qs => Some(state.clone()),
            _ => None,
        },
        measured: std::cell::OnceCell::new(),
    };
    check_travel(&setup)?;
    let summary_json = setup.dir.join("summary.json");
    let mut running = setup.summary(0, setup.meso.nodes.len(), setup.meso.facets.len());
    running.status = "running".into();
    write_summary(&summary_json, &running)?;
    // Free vibration writes its own curve format at the end.
    let curve_path = setup.dir.join("curve.csv");
    let columns = curve_columns(kind);
    let solved = match resume {
        Some((rows, extra, _)) if qs => {
            curve::continue_rows_with_columns(&curve_path, rows, extra, || {
                run_kind(&setup, progress)
            })?
        }
        Some((_, _, state)) if kind == TestKind::FreeVibration => {
            crate::solver::explicit::resume_from(state, || run_kind(&setup, progress))
        }
        Some((rows, extra, state)) => {
            curve::continue_rows_with_columns(&curve_path, rows, extra, || {
                crate::solver::explicit::resume_from(state, || run_kind(&setup, progress))
            })?
        }
        None if kind == TestKind::FreeVibration => run_kind(&setup, progress),
        None => {
            curve::stream_rows_with_columns(&curve_path, columns, || run_kind(&setup, progress))?
        }
    };
    let mut out = match solved {
        Ok(out) => out,
        Err(e) => {
            let mut s = running;
            // A stop request can leave a record too short for its result (e.g. no spectrum).
            let e = if setup.stop_requested() {
                Error::Interrupted(format!("interrupted: {e}"))
            } else {
                e
            };
            s.status = match e {
                Error::Interrupted(_) => "interrupted".into(),
                Error::Diverged { step, .. } => {
                    s.steps = step;
                    "diverged".into()
                }
                _ => "failed".into(),
            };
            s.error = Some(e.to_string());
            s.wall_seconds = setup.started.elapsed().as_secs_f64();
            write_summary(&summary_json, &s)?;
            return Err(e);
        }
    };
    if let Some(g) = setup.skipped() {
        out.warnings.push(format!(
            "the placement skipped {} particles ({:.0} mm³, {:.2} % of the {:.0} mm³ of \
             aggregate the mix calls for; [mix] skip_unplaced = true)",
            g.skipped,
            g.skipped_volume,
            100.0 * g.skipped_volume / g.target_aggregate_volume,
            g.target_aggregate_volume
        ));
    }
    if let Some(g) = &setup.generation {
        out.warnings.extend(g.warnings.iter().cloned());
    }
    // Physics that cannot be meant (issue 14, item 5): the case's keys, the curve's kinetic
    // energy before the peak, the mass added by selective scaling.
    out.warnings
        .extend(super::warnings::case_warnings(case, source));
    if !setup.stop_requested() {
        // (An interrupted curve's last row is no peak.)
        out.warnings
            .extend(super::warnings::curve_warnings(out.result.curve()));
    }
    out.warnings.extend(super::warnings::mass_scaling_warning(
        out.summary.added_mass_fraction,
    ));
    // (Only the kinds that read the key stop on it: for the others it is warned as ignored.)
    let stops = super::warnings::test_key_applies("stop_below_peak", kind);
    if let Some(f) = case.test.stop_below_peak.filter(|_| stops) {
        let rows = out.result.curve();
        if curve::record_fell_below_peak(rows, f) {
            out.summary.stopped_below_peak_at = rows.last().map(|r| r.time);
        }
    }
    out.summary.wall_seconds = setup.started.elapsed().as_secs_f64();
    if setup.stop_requested() {
        out.summary.status = "interrupted".into();
        out.warnings.push(format!(
            "interrupted: the files hold the run up to step {}",
            out.summary.steps
        ));
    }
    out.summary.warnings = out.warnings.clone();
    write_summary(&out.summary_json, &out.summary)?;
    let ck = setup.dir.join("checkpoint.json");
    if out.summary.status == "completed" && ck.exists() {
        // A finished run leaves what an uninterrupted run without checkpoints leaves.
        std::fs::remove_file(&ck).map_err(|e| Error::io(&ck, e))?;
    }
    Ok(out)
}

/// The extra columns of `curve.csv` after those of [`curve::CURVE_HEADER`] for a test `kind`.
fn curve_columns(kind: TestKind) -> &'static [&'static str] {
    match kind {
        TestKind::ThreePointBending => &super::bending::CURVE_COLUMNS,
        TestKind::UnconfinedCompression
        | TestKind::UniaxialStrain
        | TestKind::DirectTension
        | TestKind::FreeVibration
        | TestKind::Hydrostatic
        | TestKind::Triaxial => &[],
    }
}

/// Reads `dir/checkpoint.json` for `--resume`, truncates `curve.csv` to the rows it had at
/// the checkpoint and returns them, their extra columns ([`curve_columns`]) and the solver's
/// checkpoint (JSON).
fn read_resume(dir: &Path, case: &Case) -> Result<(Vec<CurveRow>, Vec<Vec<f64>>, String)> {
    let ck_path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&ck_path).map_err(|e| {
        Error::Invalid(format!(
            "--resume: no checkpoint to continue from ({}: {e}); run with --checkpoint-every \
             SECONDS first",
            ck_path.display()
        ))
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::parse(&ck_path, e.line(), format!("unreadable checkpoint: {e}")))?;
    let Some(state) = v["state"].as_str() else {
        return Err(Error::parse(&ck_path, 1, "not a checkpoint of ldpm run"));
    };
    let Some(bytes) = v["curve_bytes"].as_u64() else {
        // A test that writes its curve at the end (free vibration).
        return Ok((Vec::new(), Vec::new(), state.to_string()));
    };
    let curve_path = dir.join("curve.csv");
    let f = std::fs::OpenOptions::new()
        .write(true)
        .open(&curve_path)
        .map_err(|e| Error::io(&curve_path, e))?;
    f.set_len(bytes).map_err(|e| Error::io(&curve_path, e))?;
    drop(f);
    let text = std::fs::read_to_string(&curve_path).map_err(|e| Error::io(&curve_path, e))?;
    let extra = curve_columns(case.test.kind).len();
    let (rows, columns) = curve::read_csv_with_columns(&text, &curve_path, extra)?;
    Ok((rows, columns, state.to_string()))
}

/// Refuses a platen or load travel `velocity × end_time` (mm) larger than the specimen's size
/// (the diagonal of its nodes' bounding box, mm): such a run can only crush the specimen to
/// nothing or end in the blow-up guard; the error names `test.velocity` and its line.
fn check_travel(setup: &RunSetup<'_>) -> Result<()> {
    let t = &setup.case.test;
    let Some(v) = t.velocity else { return Ok(()) };
    let end = t
        .end_time
        .unwrap_or_else(|| super::warnings::default_end_time(t.kind));
    let (lo, hi) = crate::math::bounding_box(&setup.meso.nodes.positions);
    let size = (hi - lo).norm();
    let travel = v.abs() * end;
    if travel > size {
        return Err(setup.error(
            "test",
            "velocity",
            format!(
                "test.velocity = {v} mm/s over end_time = {end} s moves the platen or load by \
                 {travel:.4e} mm, more than the specimen's size {size:.4} mm (bounding-box \
                 diagonal)"
            ),
        ));
    }
    Ok(())
}

/// Creates the output directory `dir`, or checks it: a file there is refused, and so is a
/// directory holding the files of a run ([`RUN_FILES`]) unless `overwrite`, in which case
/// those files (and the `vtu` directory) are removed. `line` is the line of `[output] dir`
/// in `case_path`, if given there.
fn prepare_output_dir(dir: &Path, overwrite: bool, case_path: &Path, line: usize) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::parse(
            case_path,
            line,
            format!(
                "output.dir = \"{}\" is a file: the output must be a directory",
                dir.display()
            ),
        ));
    }
    let present: Vec<&str> = RUN_FILES
        .iter()
        .copied()
        .filter(|f| dir.join(f).exists())
        .collect();
    if !present.is_empty() {
        if !overwrite {
            return Err(Error::parse(
                case_path,
                line,
                format!(
                    "output.dir = \"{}\" holds the files of another run ({}): give \
                     `ldpm run --overwrite` or [output] overwrite = true to replace them, or \
                     another directory",
                    dir.display(),
                    present.join(", ")
                ),
            ));
        }
        for f in present {
            let p = dir.join(f);
            let r = if p.is_dir() {
                std::fs::remove_dir_all(&p)
            } else {
                std::fs::remove_file(&p)
            };
            r.map_err(|e| Error::io(&p, e))?;
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// A `run_<kind>` function.
pub type KindRunner = fn(&RunSetup<'_>, Option<ProgressSink<'_>>) -> Result<RunOutput>;

/// The function that runs `kind` with `solver`, if `ldpm run` has one: one arm per kind and
/// solver (`None`: not available).
pub fn runner(kind: TestKind, solver: SolverKind) -> Option<KindRunner> {
    use SolverKind::{Explicit, QuasiStatic};
    use TestKind::*;
    Some(match (kind, solver) {
        (UnconfinedCompression, Explicit) => run_unconfined_compression,
        (UnconfinedCompression, QuasiStatic) => run_unconfined_compression_qs,
        (DirectTension, Explicit) => run_direct_tension,
        (DirectTension, QuasiStatic) => run_direct_tension_qs,
        (UniaxialStrain, Explicit | QuasiStatic) => run_uniaxial_strain,
        (FreeVibration, Explicit) => run_free_vibration,
        (Hydrostatic, Explicit | QuasiStatic) => run_hydrostatic_kind,
        (Triaxial, Explicit) => run_triaxial_kind,
        (ThreePointBending, Explicit | QuasiStatic) => run_three_point_bending,
        (FreeVibration | Triaxial, QuasiStatic) => return None,
    })
}

fn write_summary(path: &Path, s: &RunSummary) -> Result<()> {
    let text = serde_json::to_string_pretty(s)
        .map_err(|e| Error::Invalid(format!("cannot serialise the summary: {e}")))?;
    std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))
}

/// The platens of `[test]` for compression.
fn compression_platens(setup: &RunSetup<'_>) -> Platens {
    setup.case.test.platens.platens()
}

/// `unconfined-compression`, explicit: [`super::axial::run_axial`] between sliding or bonded
/// platens.
pub fn run_unconfined_compression(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    let platens = compression_platens(setup);
    run_axial_kind(setup, progress, Direction::Compression, platens)
}

/// `direct-tension`, explicit: [`super::axial::run_axial`] between non-rotating grips.
pub fn run_direct_tension(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    run_axial_kind(setup, progress, Direction::Tension, Platens::Grips)
}

fn axial_test(setup: &RunSetup<'_>, direction: Direction, platens: Platens) -> Result<AxialTest> {
    let t = &setup.case.test;
    Ok(AxialTest {
        direction,
        platens,
        velocity: t.velocity.unwrap_or(5.0),
        ramp_time: t.ramp_time.unwrap_or(0.002),
        end_time: t.end_time.unwrap_or(0.2),
        area: setup.spec.shape.nominal_cross_section()?,
        rows: 1000,
        vtu_every: setup.case.output.vtu_every,
        stop_below_peak_fraction: t.stop_below_peak.unwrap_or(0.0),
    })
}

fn run_axial_kind(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
    direction: Direction,
    platens: Platens,
) -> Result<RunOutput> {
    let test = axial_test(setup, direction, platens)?;
    let law = setup.law()?;
    let solver = setup.explicit_options();
    let vtu_dir = setup.dir.join("vtu");
    let mut progress = setup.observer(progress, test.end_time)?;
    let result = run_axial_with(
        &setup.meso,
        law,
        &test,
        solver,
        Some((&vtu_dir, setup.case.output.vtu_encoding)),
        &mut progress,
    )
    .map_err(|e| setup.locate("test", e))?;
    drop(progress);
    let title = format!("{} ({})", setup.case.test.kind, setup.case.test.platens);
    curve_output(setup, result, &title, true)
}

/// Writes `curve.csv`, `curve.svg` and `cracks.svg` of a stress–strain test and fills the
/// summary (written by [`run_case_with`]).
fn curve_output(
    setup: &RunSetup<'_>,
    result: TestResult,
    title: &str,
    explicit: bool,
) -> Result<RunOutput> {
    let dir = &setup.dir;
    let curve_csv = dir.join("curve.csv");
    curve::write_csv(&curve_csv, &result.curve)?;
    let curve_svg = dir.join("curve.svg");
    curve::write_svg(&curve_svg, title, &result.curve)?;
    let mut summary = setup.summary(result.steps, result.nodes, result.facets);
    summary.curve = Some(result.summary);
    let warnings = if explicit {
        Vec::new()
    } else {
        quasi_static_numbers(setup, &mut summary, &result)
    };
    if explicit {
        summary.time_step = Some(result.dt);
        summary.mass_scaling = Some(result.mass_scaling);
        summary.target_time_step = setup.case.solver.target_time_step;
        summary.added_mass_fraction = result.added_mass_fraction;
        summary.scaled_nodes = result.scaled_nodes;
    }
    let crack_map = Some(write_crack_map(setup, &result.final_normal_opening)?);
    Ok(RunOutput {
        summary,
        vtu_files: result.vtu_files.clone(),
        result: RunResult::Curve(result),
        curve_csv,
        curve_svg,
        summary_json: dir.join("summary.json"),
        crack_map,
        warnings,
    })
}

/// Crack map: normal openings above 20 µm (visible cracks) in the middle fifth of the
/// specimen's depth (y), seen along y.
fn write_crack_map(setup: &RunSetup<'_>, openings: &[f64]) -> Result<PathBuf> {
    let meso = &setup.meso;
    let (ylo, yhi) = meso
        .nodes
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.y), b.max(p.y))
        });
    let ymid = 0.5 * (ylo + yhi);
    let slab = Some((ymid - 0.1 * (yhi - ylo), ymid + 0.1 * (yhi - ylo)));
    let crack_map = setup.dir.join("cracks.svg");
    crate::io::crackmap::write_crack_map(
        &crack_map,
        &meso.facets,
        openings,
        0.02,
        (0, 2),
        slab,
        setup.case.test.kind.name(),
    )?;
    Ok(crack_map)
}

/// A VTU series into `dir/vtu` with frames every `interval` s of the solver's clock (and one at
/// the end), or none when `output.vtu_every = 0`.
fn vtu_by_time<'m>(setup: &'m RunSetup<'_>, end: f64, scale: f64) -> Result<Option<VtuSeries<'m>>> {
    let every = setup.case.output.vtu_every;
    if every == 0 {
        return Ok(None);
    }
    // `vtu_every` counts curve rows; the tests record about 1000 rows over the run.
    let interval = end * every as f64 / 1000.0;
    let s = VtuSeries::new(
        &setup.dir.join("vtu"),
        &setup.meso.nodes,
        &setup.meso.facets,
        0,
    )?
    .encoding(setup.case.output.vtu_encoding)
    .every_time(interval)?
    .time_scale(scale)?;
    Ok(Some(s))
}

/// `uniaxial-strain`, explicit: [`super::confined::run_uniaxial_strain`] on a cylinder (axis z
/// through x = y = 0); defaults of [`UniaxialStrainTest::benchmark_2026`].
pub fn run_uniaxial_strain(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    let b = UniaxialStrainTest::benchmark_2026();
    let t = &setup.case.test;
    let test = UniaxialStrainTest {
        velocity: t.velocity.unwrap_or(b.velocity),
        ramp_time: t.ramp_time.unwrap_or(b.ramp_time),
        end_time: t.end_time.unwrap_or(b.end_time),
        rows: 1000,
    };
    let law = setup.law()?;
    let solver = setup.test_solver(test.end_time)?;
    let progress = setup.observer(progress, test.end_time)?;
    let series = vtu_by_time(setup, test.end_time, 1.0)?;
    let mut obs = (series, progress);
    let mut result = run_uniaxial_strain_observed(
        &setup.meso,
        law,
        &test,
        solver,
        LateralConfinement::Fixed,
        &mut obs,
    )
    .map_err(|e| setup.locate("test", e))?;
    let (series, progress) = obs;
    drop(progress);
    if let Some(s) = series {
        result.vtu_files = s.finish()?;
    }
    let explicit = !setup.quasi_static();
    curve_output(setup, result, "uniaxial strain", explicit)
}

/// `free-vibration`, explicit: [`super::vibration::run_free_vibration`] of an elastic
/// cantilever (`Elastic` with the material's E0 and α; base z = z_min fixed). Writes
/// `curve.csv` (monitor and tip displacements, energies), `spectrum.csv`, `curve.svg` (the
/// monitored and tip x displacements against time) and `summary.json` with
/// `first_frequency_hz`.
pub fn run_free_vibration(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    let b = FreeVibrationTest::benchmark_2026();
    let x = &setup.meso.nodes.positions;
    let (lo, hi) = x.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(mut lo, mut hi), p| {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
            (lo, hi)
        },
    );
    // The benchmark monitor point (40.2, 43.0, 179.9) of the 100×100×200 prism, scaled.
    let rel = [0.402, 0.43, 0.8995];
    let monitor = std::array::from_fn(|i| lo[i] + rel[i] * (hi[i] - lo[i]));
    let t = &setup.case.test;
    let test = FreeVibrationTest {
        load_point: t.load_point.unwrap_or(hi),
        monitor_point: t.monitor_point.unwrap_or(monitor),
        force: t.force.unwrap_or(b.force),
        ramp_time: t.ramp_time.unwrap_or(b.ramp_time),
        release_time: t.release_time.unwrap_or(b.release_time),
        end_time: t.end_time.unwrap_or(b.end_time),
        sample_interval: t.sample_interval.unwrap_or(b.sample_interval),
        min_frequency: t.min_frequency.unwrap_or(b.min_frequency),
        max_frequency: t.max_frequency.unwrap_or(b.max_frequency),
    };
    let law = Elastic::new(setup.params.e0, setup.params.alpha)
        .map_err(|e| setup.locate("material", e))?;
    let solver = setup.explicit_options();
    // The run's clock is scaled by √s (see the vibration module).
    let ts = solver.mass_scaling.sqrt();
    let progress = setup.observer(progress, test.end_time * ts)?;
    let series = vtu_by_time(setup, test.end_time * ts, ts)?;
    let mut obs = (series, progress);
    let result = run_free_vibration_with(&setup.meso, law, &test, solver, &mut obs)
        .map_err(|e| setup.locate("test", e))?;
    let (series, progress) = obs;
    drop(progress);
    let vtu_files = match series {
        Some(s) => s.finish()?,
        None => Vec::new(),
    };
    let dir = &setup.dir;
    let curve_csv = dir.join("curve.csv");
    result.write_csv(&curve_csv)?;
    result.write_spectrum_csv(&dir.join("spectrum.csv"))?;
    let curve_svg = dir.join("curve.svg");
    let mut plot = crate::io::svg::Plot::new(
        "free vibration (elastic cantilever)",
        "time [s]",
        "x displacement [mm]",
    );
    plot.series.push(crate::io::svg::Series::new(
        "monitor",
        result.rows.iter().map(|r| (r.time, r.monitor[0])).collect(),
        "#1f77b4",
    ));
    plot.series.push(crate::io::svg::Series::new(
        "tip",
        result.rows.iter().map(|r| (r.time, r.tip[0])).collect(),
        "#d62728",
    ));
    plot.write(&curve_svg)?;
    let mut summary = setup.summary(result.steps, result.nodes, result.facets);
    summary.time_step = Some(result.dt);
    summary.mass_scaling = Some(result.mass_scaling);
    summary.target_time_step = setup.case.solver.target_time_step;
    summary.added_mass_fraction = result.added_mass_fraction;
    summary.scaled_nodes = result.scaled_nodes;
    summary.vibration = Some(VibrationNumbers {
        first_frequency_hz: result.first_frequency_hz,
        first_frequency_scaled_hz: result.first_frequency_scaled_hz,
        frequency_resolution_hz: result.frequency_resolution_hz,
        deflection_at_release: result.deflection_at_release,
        max_energy_error: result.max_energy_error,
        max_energy_drift: result.max_energy_drift,
        monitor_node: result.monitor_node,
        load_node: result.load_node,
    });
    Ok(RunOutput {
        summary,
        result: RunResult::Vibration(result),
        curve_csv,
        curve_svg,
        summary_json: dir.join("summary.json"),
        vtu_files,
        crack_map: None,
        warnings: Vec::new(),
    })
}

/// `unconfined-compression`, quasi-static: [`run_axial_quasi_static`] between sliding or
/// bonded platens.
pub fn run_unconfined_compression_qs(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    let platens = compression_platens(setup);
    run_axial_quasi_static(setup, progress, Direction::Compression, platens)
}

/// `direct-tension`, quasi-static: [`run_axial_quasi_static`] between non-rotating grips.
pub fn run_direct_tension_qs(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    run_axial_quasi_static(setup, progress, Direction::Tension, Platens::Grips)
}

/// The checkpoint of a quasi-static run of `ldpm run`: the solver's and the load-step loop's.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: serde::Serialize + serde::de::DeserializeOwned")]
struct QuasiStaticRunCheckpoint<S> {
    solver: crate::solver::quasi_static::QuasiStaticCheckpoint<S>,
    /// The next increment (mm of platen travel).
    increment: f64,
    iterations: usize,
    cuts: usize,
    energy: Energy,
}

/// An axial test with the quasi-static Newton solver ([`QuasiStatic`], displacement control):
/// the boundary conditions of the explicit test ([`axial_boundary_conditions`]: the moving
/// platen at the test's velocity after its ramp, every platen kind, the tilting one a rigid
/// tie), solved statically with the test's time as pseudo-time λ (s), from 0 to the time at
/// which the platen has travelled `end_strain · L`, in load steps starting at the time the
/// platen needs for `increment · L`. A step that does not converge ends
/// the run early with a warning; the curve up to the last converged step is kept. The energy
/// columns hold the external work of the platen reaction (trapezoidal), the internal work and
/// the dissipated energy of the facets (no kinetic energy).
pub fn run_axial_quasi_static(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
    direction: Direction,
    platens: Platens,
) -> Result<RunOutput> {
    let t0 = Instant::now();
    let ax = axial_test(setup, direction, platens)?;
    let sign = match direction {
        Direction::Compression => 1.0,
        Direction::Tension => -1.0,
    };
    // The explicit test's platen motion; the pseudo-time at which it has travelled d (mm).
    let (v, ramp) = (ax.velocity, ax.ramp_time);
    let motion = Prescribed::Velocity(History::Ramp {
        value: -sign * v,
        t0: ramp,
    });
    let time_for = |d: f64| {
        if d >= 0.5 * v * ramp {
            d / v + 0.5 * ramp
        } else {
            (2.0 * ramp * d / v).sqrt()
        }
    };
    let axb = axial_boundary_conditions(&setup.meso.nodes.positions, platens, &motion)
        .map_err(|e| setup.locate("test", e))?;
    let len = axb.length;
    let (bcs, top, platen) = (axb.bcs, axb.platen_reactions, axb.platen_nodes);
    let end_strain = setup
        .case
        .test
        .end_strain
        .unwrap_or_else(|| (ax.velocity * (ax.end_time - 0.5 * ax.ramp_time)).max(0.0) / len);
    if !(end_strain.is_finite() && end_strain > 0.0) {
        return Err(setup.error(
            "test",
            "end_strain",
            format!("test.end_strain = {end_strain}: must be > 0"),
        ));
    }
    let increment = setup.case.solver.increment.unwrap_or(end_strain / 100.0);
    let opts = setup.quasi_static_options();
    let law = setup.law()?;
    let mut model = model_from_mesostructure(&setup.meso, law)?;
    let mut qs = QuasiStatic::new(&mut model, bcs, Control::LoadFactor, opts.clone())?;
    let end = time_for(end_strain * len);
    let inc0 = time_for(increment * len).min(end);
    let vtu_every = setup.case.output.vtu_every;
    let mut series = if vtu_every > 0 {
        Some(
            VtuSeries::new(
                &setup.dir.join("vtu"),
                &setup.meso.nodes,
                &setup.meso.facets,
                vtu_every,
            )?
            .encoding(setup.case.output.vtu_encoding),
        )
    } else {
        None
    };
    let mut progress = progress_for(progress, 1.0)?;
    let nn = setup.meso.nodes.len();
    let zeros = vec![Vec6::zeros(); nn];
    let mut energy = Energy::default();
    let mut rows = vec![CurveRow::new(0.0, 0.0, 0.0, len, ax.area, &energy)];
    // A VTU frame of the converged state of `step`, or (`resume`) the series continued there.
    let frame_or_resume = |series: &mut Option<VtuSeries<'_>>,
                           qs: &QuasiStatic,
                           model: &Model<Ldpm2011>,
                           step: usize,
                           energy: &Energy,
                           resume: bool|
     -> Result<()> {
        if let Some(s) = series {
            let q = qs.displacements();
            let f: Vec<Vec6> = qs
                .internal_forces()
                .chunks(6)
                .map(Vec6::from_column_slice)
                .collect();
            let ctx = StepContext {
                step,
                time: qs.lambda(),
                dt: 0.0,
                mass_scaling: 1.0,
                model,
                q: &q,
                v: &zeros,
                f_int: &f,
                reactions: &[],
                energy,
            };
            if resume {
                crate::solver::Observer::on_resume(s, &ctx);
            } else {
                s.write_frame(&ctx)?;
            }
        }
        Ok(())
    };
    let frame =
        |series: &mut Option<VtuSeries<'_>>,
         qs: &QuasiStatic,
         model: &Model<Ldpm2011>,
         step: usize,
         energy: &Energy| frame_or_resume(series, qs, model, step, energy, false);
    let max_inc = inc0 * opts.max_increment_factor;
    let mut inc = inc0;
    let mut stopped = None;
    let (mut iterations, mut cuts) = (0usize, 0usize);
    let (mut f_prev, mut u_prev) = (0.0, 0.0);
    match &setup.quasi_static_resume {
        None => frame(&mut series, &qs, &model, 0, &energy)?,
        Some(json) => {
            // Continue an interrupted run: the solver, this loop's counters, the rows (the
            // live curve has all but the initial one) and the VTU series.
            let ck: QuasiStaticRunCheckpoint<<Ldpm2011 as crate::law::FacetLaw>::State> =
                serde_json::from_str(json).map_err(|e| {
                    Error::Invalid(format!("resume: unreadable quasi-static checkpoint: {e}"))
                })?;
            qs.restore(&mut model, ck.solver)?;
            (inc, iterations, cuts, energy) = (ck.increment, ck.iterations, ck.cuts, ck.energy);
            rows.extend(curve::take_restored_rows());
            // The last row's force and platen travel.
            (f_prev, u_prev) = rows
                .last()
                .map_or((0.0, 0.0), |r| (r.force, r.displacement));
            frame_or_resume(&mut series, &qs, &model, qs.steps(), &energy, true)?;
        }
    }
    let ck_path = setup.dir.join("checkpoint.json");
    let mut last_checkpoint = Instant::now();
    let tol = 1e-12 * end;
    while end - qs.lambda() > tol {
        if setup.stop_requested() {
            stopped = Some(format!("interrupted after load step {}", qs.steps()));
            break;
        }
        let take = inc.min(end - qs.lambda());
        let res = match qs.advance(&mut model, take) {
            Ok(r) => r,
            Err(e @ Error::NoConvergence { .. }) => {
                stopped = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e),
        };
        iterations += res.iterations;
        cuts += res.cuts;
        if res.cuts > 0 {
            inc = res.increment.abs();
        } else if res.iterations <= opts.easy_iterations && take == inc {
            inc = (inc * opts.growth).min(max_inc);
        }
        let force = -sign * resultant(&res.reactions, &top);
        let u = -sign * platen.of(&qs.displacements());
        energy.external_work += 0.5 * (f_prev + force) * (u - u_prev);
        (f_prev, u_prev) = (force, u);
        let m = &model;
        energy.internal_work = m.internal_work();
        energy.dissipated = m
            .committed_states()
            .iter()
            .enumerate()
            .map(|(k, st)| m.facet_info(k).area * Ldpm2011::dissipated_energy(st))
            .sum();
        curve::record(
            &mut rows,
            CurveRow::new(res.lambda, u, force, len, ax.area, &energy),
        );
        if vtu_every > 0 && res.step.is_multiple_of(vtu_every) {
            frame(&mut series, &qs, &model, res.step, &energy)?;
        }
        if curve::record_fell_below_peak(&rows, ax.stop_below_peak_fraction) {
            break;
        }
        if let Some(p) = progress.as_mut() {
            p.update(res.step, res.lambda / end);
        }
        if setup
            .checkpoint_every
            .is_some_and(|every| last_checkpoint.elapsed().as_secs_f64() >= every)
        {
            let ck = QuasiStaticRunCheckpoint {
                solver: qs.checkpoint(&model)?,
                increment: inc,
                iterations,
                cuts,
                energy,
            };
            let json = serde_json::to_string(&ck)
                .map_err(|e| Error::Invalid(format!("checkpoint: {e}")))?;
            // A failed write leaves the previous checkpoint; the run goes on.
            let _ = write_checkpoint(&ck_path, res.step, &json);
            last_checkpoint = Instant::now();
        }
    }
    let steps = qs.steps();
    if let Some(p) = progress.as_mut() {
        p.finish(steps);
    }
    drop(progress);
    if series.as_ref().is_some_and(|s| s.frames() > 0)
        && steps > 0
        && !steps.is_multiple_of(vtu_every.max(1))
    {
        frame(&mut series, &qs, &model, steps, &energy)?;
    }
    let vtu_files = match series {
        Some(s) => s.finish()?,
        None => Vec::new(),
    };
    let final_strain = -sign * platen.of(&qs.displacements()) / len;
    let summary = curve::summarize(&rows);
    let result = TestResult {
        summary,
        steps,
        dt: 0.0,
        mass_scaling: 1.0,
        added_mass_fraction: None,
        scaled_nodes: None,
        nodes: model.n_nodes(),
        facets: model.n_facets(),
        wall_seconds: t0.elapsed().as_secs_f64(),
        vtu_files,
        final_fields: super::axial::facet_fields(&model),
        final_normal_opening: super::axial::normal_openings(&model),
        curve: rows,
        stopped: stopped.clone(),
        newton_iterations: iterations,
        cuts,
    };
    let title = format!(
        "{} ({}, quasi-static)",
        setup.case.test.kind, setup.case.test.platens
    );
    let mut out = curve_output(setup, result, &title, false)?;
    out.summary.quasi_static = Some(QuasiStaticNumbers {
        newton_iterations: iterations,
        cuts,
        final_strain,
        stopped: stopped.clone(),
    });
    if let Some(s) = stopped {
        out.warnings = vec![format!(
            "the quasi-static run stopped at strain {final_strain:.3e} of {end_strain:.3e}: {s}"
        )];
    }
    Ok(out)
}

/// Writes `curve.csv` (with `csv` when given, else the plain curve), `curve.svg` and, when the
/// run reports normal openings, `cracks.svg`, and fills the summary of an explicit run.
fn pressure_or_bending_output(
    setup: &RunSetup<'_>,
    result: TestResult,
    csv: Option<&super::bending::BendingResult>,
) -> Result<RunOutput> {
    let dir = &setup.dir;
    let curve_csv = dir.join("curve.csv");
    match csv {
        Some(b) => b.write_csv(&curve_csv)?,
        None => curve::write_csv(&curve_csv, &result.curve)?,
    }
    let curve_svg = dir.join("curve.svg");
    curve::write_svg(&curve_svg, setup.case.test.kind.name(), &result.curve)?;
    let mut summary = setup.summary(result.steps, result.nodes, result.facets);
    summary.curve = Some(result.summary);
    if !setup.quasi_static() {
        summary.time_step = Some(result.dt);
        summary.mass_scaling = Some(result.mass_scaling);
        summary.target_time_step = setup.case.solver.target_time_step;
        summary.added_mass_fraction = result.added_mass_fraction;
        summary.scaled_nodes = result.scaled_nodes;
    }
    let warnings = quasi_static_numbers(setup, &mut summary, &result);
    let crack_map = if result.final_normal_opening.is_empty() {
        None
    } else {
        Some(write_crack_map(setup, &result.final_normal_opening)?)
    };
    Ok(RunOutput {
        summary,
        vtu_files: Vec::new(),
        result: RunResult::Curve(result),
        curve_csv,
        curve_svg,
        summary_json: dir.join("summary.json"),
        crack_map,
        warnings,
    })
}

/// For a quasi-static run of a kind solved through [`super::solve::Prepared`]: its numbers in
/// `summary.json` (the strain of the last row) and, when a load step did not converge before
/// the end time, the warning that says so. Nothing for an explicit run.
fn quasi_static_numbers(
    setup: &RunSetup<'_>,
    summary: &mut RunSummary,
    result: &TestResult,
) -> Vec<String> {
    if !setup.quasi_static() {
        return Vec::new();
    }
    let final_strain = result.curve.last().map_or(0.0, |r| r.strain);
    summary.quasi_static = Some(QuasiStaticNumbers {
        newton_iterations: result.newton_iterations,
        cuts: result.cuts,
        final_strain,
        stopped: result.stopped.clone(),
    });
    match &result.stopped {
        Some(s) => vec![format!(
            "the quasi-static run stopped at time {:.4e} s (strain {final_strain:.3e}): {s}",
            result.curve.last().map_or(0.0, |r| r.time)
        )],
        None => Vec::new(),
    }
}

/// `hydrostatic`, explicit: [`super::hydrostatic::run_hydrostatic`] with `test.confinement` =
/// the final pressure (MPa, default 300) reached at `end_time` (s, default 0.1) with a smooth
/// start; `strain`/`stress` of the curve are the volumetric strain and the pressure.
pub fn run_hydrostatic_kind(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    use super::hydrostatic::{run_hydrostatic_observed, HydrostaticTest};
    let t = &setup.case.test;
    if let Some(p) = t.confinement.filter(|&p| p <= 0.0) {
        return Err(setup.error(
            "test",
            "confinement",
            format!("test.confinement = {p}: the hydrostatic pressure must be > 0 (MPa)"),
        ));
    }
    let test = HydrostaticTest::linear(
        t.confinement.unwrap_or(300.0),
        t.end_time.unwrap_or(0.1),
        1000,
    )
    .map_err(|e| setup.locate("test", e))?;
    let mut progress = setup.observer(progress, test.end_time)?;
    let r = run_hydrostatic_observed(
        &setup.meso,
        setup.law()?,
        &test,
        setup.test_solver(test.end_time)?,
        &mut progress,
    )
    .map_err(|e| setup.locate("test", e))?;
    drop(progress);
    let result = TestResult {
        curve: r.curve,
        summary: r.summary,
        steps: r.steps,
        dt: r.dt,
        mass_scaling: r.mass_scaling,
        added_mass_fraction: r.added_mass_fraction,
        scaled_nodes: r.scaled_nodes,
        nodes: r.nodes,
        facets: r.facets,
        wall_seconds: r.wall_seconds,
        vtu_files: Vec::new(),
        final_fields: Vec::new(),
        final_normal_opening: Vec::new(),
        stopped: r.stopped,
        newton_iterations: r.quasi_static.map_or(0, |q| q.iterations),
        cuts: r.quasi_static.map_or(0, |q| q.cuts),
    };
    pressure_or_bending_output(setup, result, None)
}

/// `triaxial`, explicit: [`super::triaxial::run_triaxial`] — `test.confinement` = σ_c (MPa,
/// default 0) over `confinement_time` (s, default 0.01) and a `hold_time` (s, default 0.002),
/// then the platen at `velocity` (mm/s, default 20) after `ramp_time` to `end_time` (s).
pub fn run_triaxial_kind(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    use super::triaxial::{run_triaxial_observed, TriaxialTest};
    let t = &setup.case.test;
    let test = TriaxialTest {
        confinement: t.confinement.unwrap_or(0.0),
        confinement_time: t.confinement_time.unwrap_or(0.01),
        hold_time: t.hold_time.unwrap_or(0.002),
        velocity: t.velocity.unwrap_or(20.0),
        ramp_time: t.ramp_time.unwrap_or(0.002),
        end_time: t.end_time.unwrap_or(0.1),
        rows: 1000,
    };
    let mut progress = setup.observer(progress, test.total_time())?;
    let r = run_triaxial_observed(
        &setup.meso,
        setup.law()?,
        &test,
        setup.explicit_options(),
        &mut progress,
    )
    .map_err(|e| setup.locate("test", e))?;
    drop(progress);
    let result = TestResult {
        curve: r.curve,
        summary: r.summary,
        steps: r.steps[0] + r.steps[1],
        dt: r.dt,
        mass_scaling: r.mass_scaling,
        added_mass_fraction: r.added_mass_fraction,
        scaled_nodes: r.scaled_nodes,
        nodes: r.nodes,
        facets: r.facets,
        wall_seconds: r.wall_seconds,
        vtu_files: Vec::new(),
        final_fields: r.final_fields,
        final_normal_opening: Vec::new(),
        stopped: None,
        newton_iterations: 0,
        cuts: 0,
    };
    pressure_or_bending_output(setup, result, None)
}

/// The solver of a three-point-bending run: [`RunSetup::test_solver`], or with `test.end_cmod`
/// (quasi-static only, checked when the case is read) the quasi-static solver following the
/// CMOD to it, the first step `solver.increment` mm of CMOD (default end_cmod / 100).
fn bending_solver(setup: &RunSetup<'_>, end_time: f64) -> Result<TestSolver> {
    let Some(end) = setup.case.test.end_cmod else {
        return setup.test_solver(end_time);
    };
    let increment = setup.case.solver.increment.unwrap_or(end / 100.0);
    if !(increment > 0.0 && increment <= end) {
        return Err(setup.error(
            "solver",
            "increment",
            format!(
                "solver.increment = {increment}: with test.end_cmod the first load step is a \
                 CMOD in (0, end_cmod = {end}] mm"
            ),
        ));
    }
    Ok(TestSolver::QuasiStatic(QuasiStaticRun {
        options: setup.quasi_static_options(),
        increment: 0.01 * end_time,
        follow: super::solve::Follow::Opening { end, increment },
    }))
}

/// `three-point-bending`, explicit: a `notched-prism` core on the study's condensed elastic arms
/// ([`super::bending::ElasticArm::for_core`], of the core's section), supports `span` mm apart
/// (default 1126) with `overhang` mm of arm beyond each (default 12.5), the load-point
/// velocity `velocity` (mm/s, default 15) after `ramp_time` to `end_time`; `curve.csv` gets a
/// `cmod` column (mm).
pub fn run_three_point_bending(
    setup: &RunSetup<'_>,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunOutput> {
    use super::bending::{
        run_bending_with_arms_observed, BendingTest, ElasticArm, STUDY_OVERHANG, STUDY_SPAN,
    };
    let Shape::NotchedPrism { lx, ly, lz, b, .. } = setup.spec.shape else {
        return Err(setup.error(
            "specimen",
            "shape",
            format!(
                "test.kind = \"three-point-bending\" needs specimen.shape = \"notched-prism\" (got \"{}\")",
                setup.spec.shape.name()
            ),
        ));
    };
    let t = &setup.case.test;
    let span = t.span.unwrap_or(STUDY_SPAN);
    let arm = |left: bool| {
        ElasticArm::for_core(left, lx, ly, lz, span, t.overhang.unwrap_or(STUDY_OVERHANG))
            .map_err(|e| setup.locate("test", e))
    };
    let arms = [arm(true)?, arm(false)?];
    let test = BendingTest {
        notch_width: b,
        velocity: t.velocity.unwrap_or(15.0),
        ramp_time: t.ramp_time.unwrap_or(0.002),
        end_time: t.end_time.unwrap_or(0.1),
        stop_below_peak_fraction: t.stop_below_peak.unwrap_or(0.0),
        ..BendingTest::benchmark_2026(span)
    };
    let mut progress = setup.observer(progress, test.end_time)?;
    let r = run_bending_with_arms_observed(
        &setup.meso,
        setup.law()?,
        &test,
        arms,
        bending_solver(setup, test.end_time)?,
        &mut progress,
    )
    .map_err(|e| setup.locate("test", e))?;
    drop(progress);
    let result = TestResult {
        curve: r.curve.clone(),
        summary: r.summary,
        steps: r.steps,
        dt: r.dt,
        mass_scaling: r.mass_scaling,
        added_mass_fraction: r.target_time_step.map(|_| r.added_mass_fraction),
        scaled_nodes: r.target_time_step.map(|_| r.scaled_nodes),
        nodes: r.nodes,
        facets: r.facets,
        wall_seconds: r.wall_seconds,
        vtu_files: Vec::new(),
        final_fields: r.final_fields.clone(),
        final_normal_opening: r.final_normal_opening.clone(),
        stopped: r.stopped.clone(),
        newton_iterations: r.quasi_static.map_or(0, |q| q.iterations),
        cuts: r.quasi_static.map_or(0, |q| q.cuts),
    };
    pressure_or_bending_output(setup, result, Some(&r))
}

/// Reads and runs a case file (replacing the files of an earlier run in its output directory).
pub fn run_case_file(path: &Path) -> Result<RunOutput> {
    run_case_file_with(path, None)
}

/// Reads and runs a case file with a progress sink.
pub fn run_case_file_with(path: &Path, progress: Option<ProgressSink<'_>>) -> Result<RunOutput> {
    let control = RunControl {
        overwrite: true,
        ..RunControl::default()
    };
    run_case_file_controlled(path, progress, &control)
}

/// Reads and runs a case file with a progress sink and the controls of `ldpm run`
/// ([`run_case_controlled`]).
pub fn run_case_file_controlled(
    path: &Path,
    progress: Option<ProgressSink<'_>>,
    control: &RunControl,
) -> Result<RunOutput> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let case = Case::from_toml(&text, path)?;
    run_case_controlled(&case, &text, path, progress, control)
}
