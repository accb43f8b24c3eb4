//! The `ldpm generate` job: a specimen's mesostructure written in the Chrono Workbench layout,
//! as VTU files for ParaView, and summarised in `summary.json`.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::mesostructure::Mesostructure;
use crate::specimen::{GenerateSummary, PhaseReport, SpecimenSpec};

/// The `summary.json` of a generation run (volumes mm³, lengths mm, time s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationSummaryFile {
    /// Particles placed.
    pub particles: usize,
    /// Surface nodes (including any added by boundary recovery).
    pub surface_nodes: usize,
    /// Specimen volume, mm³.
    pub specimen_volume: f64,
    /// Aggregate volume fraction v_a of the mix (formulation §1.1).
    pub aggregate_volume_fraction: f64,
    /// Simulated aggregate volume V_a0 (§1.2), mm³.
    pub target_aggregate_volume: f64,
    /// Volume of the placed particles, mm³.
    pub placed_aggregate_volume: f64,
    /// Smallest surface-to-surface distance between two particles, mm.
    pub min_gap: Option<f64>,
    /// The seed.
    pub seed: u64,
    /// Tetrahedra.
    pub tets: usize,
    /// Facets (12 per tet).
    pub facets: usize,
    /// Σ |V_tet|, mm³.
    pub tet_volume_sum: f64,
    /// Σ cell volumes, mm³.
    pub cell_volume_sum: f64,
    /// Surface nodes added by boundary recovery.
    pub recovery_added_nodes: usize,
    /// Distance of the closest pair of nodes, mm.
    pub min_node_distance: f64,
    /// Stable explicit time step at physical mass, s: 0.85 × the Gershgorin bound 2/ω_max
    /// (formulation §7.1, [`crate::solver::timestep::stable_time_step`]) of the elastic
    /// lattice with the `benchmark-2026` parameters (E0 = 60 273 MPa, α = 0.25, normal
    /// modulus bound `max(E_N, E_max)`), unconstrained. Other materials scale it by
    /// `√(E_ref/E)`.
    pub stable_time_step: f64,
    /// Wall time of the generation (without writing files), s.
    pub seconds: f64,
}

impl GenerationSummaryFile {
    /// Collects the summary of a generation.
    pub fn new(summary: &GenerateSummary, seed: u64) -> Self {
        let g = &summary.generation;
        let m = &summary.mesostructure;
        GenerationSummaryFile {
            particles: g.particles,
            surface_nodes: m.surface_nodes,
            specimen_volume: g.specimen_volume,
            aggregate_volume_fraction: g.aggregate_volume_fraction,
            target_aggregate_volume: g.target_aggregate_volume,
            placed_aggregate_volume: g.placed_aggregate_volume,
            min_gap: g.min_gap,
            seed,
            tets: m.tets,
            facets: m.facets,
            tet_volume_sum: m.tet_volume_sum,
            cell_volume_sum: m.cell_volume_sum,
            recovery_added_nodes: summary.recovery_added_nodes,
            min_node_distance: summary.min_node_distance,
            stable_time_step: f64::NAN,
            seconds: summary.seconds,
        }
    }
}

/// The stable explicit step (s) of `meso` at physical mass with the `benchmark-2026` law:
/// 0.85 × the Gershgorin bound (see [`GenerationSummaryFile::stable_time_step`]).
pub fn benchmark_stable_time_step(meso: &Mesostructure) -> Result<f64> {
    let law = crate::law::Ldpm2011::new(crate::law::Ldpm2011Params::benchmark_2026())?;
    let model = crate::lab::axial::model_from_mesostructure(meso, law)?;
    crate::solver::timestep::stable_time_step(&model, 0.85)
}

/// What [`run_generate`] produced.
#[derive(Clone, Debug)]
pub struct GenerateOutput {
    /// The mesostructure.
    pub mesostructure: Mesostructure,
    /// The summary written to `summary.json`.
    pub summary: GenerationSummaryFile,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Generates the mesostructure of `spec` with `seed` and writes into `out`: the five
/// Workbench files `<prefix>-data-{particles,nodes,tets,facets,facetsVertices}.dat`, the VTU
/// files `<prefix>-{particles,tets,facets}.vtu` and `summary.json`.
pub fn run_generate(
    spec: &SpecimenSpec,
    seed: u64,
    out: &Path,
    prefix: &str,
) -> Result<GenerateOutput> {
    run_generate_with_progress(spec, seed, out, prefix, &mut |_| {})
}

/// [`run_generate`] reporting the generation phases to `on_phase`
/// ([`Mesostructure::generate_with_progress`]).
pub fn run_generate_with_progress(
    spec: &SpecimenSpec,
    seed: u64,
    out: &Path,
    prefix: &str,
    on_phase: &mut dyn FnMut(&PhaseReport),
) -> Result<GenerateOutput> {
    let (meso, summary) = Mesostructure::generate_with_progress(spec, seed, on_phase)?;
    let mut summary_file = GenerationSummaryFile::new(&summary, seed);
    summary_file.stable_time_step = benchmark_stable_time_step(&meso)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let mut files = meso.write_workbench(out, prefix)?;
    files.extend(meso.write_vtu(out, prefix)?);
    let summary = summary_file;
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Invalid(format!("cannot serialise the summary: {e}")))?;
    std::fs::write(&path, text + "\n").map_err(|e| Error::io(&path, e))?;
    files.push(path);
    Ok(GenerateOutput {
        mesostructure: meso,
        summary,
        files,
    })
}
