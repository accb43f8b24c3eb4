//! `ldpm`: the command-line front end of the ldpm library.
//!
//! Thin by design: parse arguments, call the library, print a summary. Every error is one line
//! on stderr and a non-zero exit status.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use clap::{Parser, Subcommand};

use ldpm::domain::Shape;
use ldpm::geometry::FacetNormal;
use ldpm::lab::generate::{run_generate, run_generate_with_progress};
use ldpm::placement::PlacementOptions;
use ldpm::psd::MixDesign;
use ldpm::specimen::SpecimenSpec;
use ldpm::{Error, Result};

#[derive(Parser)]
#[command(
    name = "ldpm",
    version,
    about = "Lattice Discrete Particle Model of concrete"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a specimen's mesostructure (particles, tets, facets) in the Workbench layout.
    Generate(GenerateArgs),
    /// Operations on Chrono Workbench files.
    #[command(subcommand)]
    Workbench(WorkbenchCommand),
    /// Run a virtual test described by a case file (TOML).
    Run {
        /// The case file.
        case: PathBuf,
        /// Report progress on stderr even when it is not a terminal (one line per report);
        /// on a terminal a progress bar with an ETA is always shown.
        #[arg(long)]
        progress: bool,
        /// Replace the files of an earlier run in the output directory (as `[output]
        /// overwrite = true`); without it such a directory is refused.
        #[arg(long)]
        overwrite: bool,
        /// Run even when the estimated memory exceeds the machine's available memory.
        #[arg(long)]
        no_memory_check: bool,
        /// Write `checkpoint.json` into the output directory at most every SECONDS of wall
        /// time (every explicit kind; quasi-static unconfined compression and direct tension).
        #[arg(long, value_name = "SECONDS")]
        checkpoint_every: Option<f64>,
        /// Continue an interrupted or killed run from the `checkpoint.json` of its output
        /// directory; the files come out as those of the uninterrupted run.
        #[arg(long)]
        resume: bool,
    },
    /// Drive the 12 facets of one tetrahedron through a load case (all 24 DOFs prescribed).
    SingleTet(SingleTetArgs),
}

#[derive(clap::Args)]
struct SingleTetArgs {
    /// Workbench particle file of one tet (4 nodes with diameters; the tet is nodes 0–3).
    #[arg(long)]
    particles: PathBuf,
    /// Load case: 1–7 (the built-in decks of the single-tet study) or the path of a deck (.inp).
    #[arg(long)]
    case: String,
    /// Parameter file: our JSON or the jax-ldpm key set.
    #[arg(long)]
    params: PathBuf,
    /// Time step, s.
    #[arg(long, default_value_t = 0.01)]
    dt: f64,
    /// Volumetric strain: nonlinear (Chrono, JAX-LDPM) or linear (OAS).
    #[arg(long, default_value = "nonlinear")]
    volumetric: String,
    /// Output TSV file.
    #[arg(long)]
    out: PathBuf,
}

fn single_tet(a: &SingleTetArgs) -> Result<()> {
    use ldpm::lab::single_tet::{run_builtin, run_files, SingleTetOptions};
    use ldpm::mechanics::kinematics::VolumetricStrain;
    let volumetric = match a.volumetric.as_str() {
        "nonlinear" => VolumetricStrain::Nonlinear,
        "linear" => VolumetricStrain::Linear,
        v => {
            return Err(Error::param(
                "volumetric",
                v,
                "expected nonlinear or linear",
            ))
        }
    };
    let opts = SingleTetOptions {
        dt: a.dt,
        volumetric,
        ..SingleTetOptions::default()
    };
    let mut inputs = vec![
        ("--particles", a.particles.clone()),
        ("--params", a.params.clone()),
    ];
    if a.case.parse::<usize>().is_err() {
        inputs.push(("--case", PathBuf::from(&a.case)));
    }
    refuse_input_as_output("--out", &a.out, &inputs)?;
    let h = match a.case.parse::<usize>() {
        Ok(k) => run_builtin(&a.particles, k, &a.params, &opts)?,
        Err(_) => run_files(&a.particles, &a.case, &a.params, &opts)?,
    };
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    h.write_tsv_file(&a.out)?;
    println!(
        "{} steps, peak facet stress {:.6} MPa; wrote {}",
        h.steps.len(),
        h.peak_stress(),
        a.out.display()
    );
    Ok(())
}

/// `path` made absolute and free of `.`, `..` and links as far as it exists (the rest appended
/// as written), so that two spellings of one file compare equal even before it is created.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(dir), Some(name)) => {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            resolved(dir).join(name)
        }
        _ => path.to_path_buf(),
    }
}

/// Refuses an output file (`flag` = `out`) that is one of the `inputs` (flag, path): writing it
/// would replace that input.
fn refuse_input_as_output(flag: &str, out: &Path, inputs: &[(&str, PathBuf)]) -> Result<()> {
    let o = resolved(out);
    for (name, p) in inputs {
        if resolved(p) == o {
            return Err(Error::param(
                flag,
                out.display(),
                &format!(
                    "is the input file of {name}; writing the output there would replace it \
                     (choose another output path)"
                ),
            ));
        }
    }
    Ok(())
}

/// Refuses an output directory (`flag`) that exists as something other than a directory.
fn require_directory(flag: &str, dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::param(
            flag,
            dir.display(),
            "must be a directory (it is an existing file); the outputs are written into it",
        ));
    }
    Ok(())
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// prism | cylinder | dogbone | notched-prism | mesh
    #[arg(long, default_value = "prism")]
    shape: String,
    /// Sizes in mm: prism LX,LY,LZ; cylinder D,H; dogbone W,H,T,G,w; notched-prism LX,LY,LZ,b,a.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    size: Vec<f64>,
    /// Closed triangle mesh (STL or OBJ) for --shape mesh.
    #[arg(long)]
    mesh: Option<PathBuf>,
    /// Minimum particle size d0, mm.
    #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
    d0: f64,
    /// Maximum aggregate size da, mm.
    #[arg(long, default_value_t = 12.0, allow_negative_numbers = true)]
    da: f64,
    /// Fuller exponent n_F (0 < n_F < 3).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    fuller: f64,
    /// Cement content, kg/m³.
    #[arg(long, default_value_t = 375.0, allow_negative_numbers = true)]
    cement: f64,
    /// Water/cement ratio.
    #[arg(long, default_value_t = 0.4, allow_negative_numbers = true)]
    wc: f64,
    /// Entrapped air volume fraction.
    #[arg(long, default_value_t = 0.03, allow_negative_numbers = true)]
    air: f64,
    /// Surface-node spacing h, mm (default 1.5·d0).
    #[arg(long)]
    spacing: Option<f64>,
    /// Minimum gap between particles in units of d0.
    #[arg(long, default_value_t = 0.2)]
    gap: f64,
    /// Skip particles that cannot be placed (and report the deficit) instead of failing.
    #[arg(long)]
    skip_unplaced: bool,
    /// Move the curved faces' surface nodes along their normal so that the tets fill the
    /// specimen's volume exactly (docs/meshing.md, "Volume").
    #[arg(long)]
    conform_volume: bool,
    /// Concrete density for the cell masses, t/mm³.
    #[arg(long, default_value_t = 2.338e-9)]
    density: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// File-name prefix.
    #[arg(long, default_value = "ldpm")]
    prefix: String,
    /// Report the generation phases on stderr.
    #[arg(long)]
    progress: bool,
    /// Generate even when the estimated memory exceeds the machine's available memory.
    #[arg(long)]
    no_memory_check: bool,
}

/// How to get past a refused memory check.
const MEMORY_HINT: &str =
    "make the specimen smaller or d0 larger, or pass --no-memory-check to try anyway";

#[derive(Subcommand)]
enum WorkbenchCommand {
    /// Recompute the facets of an existing Workbench mesostructure.
    Tessellate {
        /// Particle file (`n x y z d`, d = 0 for surface nodes).
        #[arg(long)]
        particles: PathBuf,
        /// Tet file (zero-based node ids).
        #[arg(long)]
        tets: PathBuf,
        /// Nominal minimum particle size d0, mm (surface nodes act with 1.1·d0).
        #[arg(long, allow_negative_numbers = true)]
        d0: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// File-name prefix.
        #[arg(long, default_value = "ldpm")]
        prefix: String,
    },
}

fn spec_from(a: &GenerateArgs) -> Result<SpecimenSpec> {
    let mix = MixDesign::new(a.cement, a.wc, a.air)?;
    Ok(SpecimenSpec {
        shape: Shape::parse(&a.shape, &a.size, a.mesh.as_deref())?,
        d0: a.d0,
        da: a.da,
        fuller_exponent: a.fuller,
        mix,
        placement: PlacementOptions {
            gap_coefficient: a.gap,
            surface_spacing: a.spacing,
            skip_on_failure: a.skip_unplaced,
            conform_volume: a.conform_volume,
            ..PlacementOptions::default()
        },
        density: a.density,
        normal: FacetNormal::Projected,
    })
}

fn generate(a: &GenerateArgs) -> Result<()> {
    let spec = spec_from(a)?;
    require_directory("--out", &a.out)?;
    let est = ldpm::lab::estimate::estimate_generation(&spec)?;
    println!(
        "estimate: {est}, {} of memory",
        ldpm::lab::estimate::bytes(est.memory_bytes)
    );
    if !a.no_memory_check {
        ldpm::lab::estimate::check_memory(
            "ldpm generate",
            est.memory_bytes,
            ldpm::lab::estimate::available_memory(),
            MEMORY_HINT,
        )?;
    }
    let out = if a.progress {
        run_generate_with_progress(&spec, a.seed, &a.out, &a.prefix, &mut |r| {
            eprintln!("generation: {r}")
        })?
    } else {
        run_generate(&spec, a.seed, &a.out, &a.prefix)?
    };
    let s = &out.summary;
    println!(
        "{} particles, {} surface nodes, {} tets, {} facets in {:.2} s",
        s.particles, s.surface_nodes, s.tets, s.facets, s.seconds
    );
    println!(
        "aggregate volume {:.0} of {:.0} mm³ targeted; specimen {:.0} mm³, tets {:.0} mm³",
        s.placed_aggregate_volume, s.target_aggregate_volume, s.specimen_volume, s.tet_volume_sum
    );
    println!(
        "nearest nodes {:.3} mm apart; {} surface nodes added by boundary recovery; stable step \
         {:.3e} s at physical mass (benchmark-2026 material)",
        s.min_node_distance, s.recovery_added_nodes, s.stable_time_step
    );
    println!("wrote {} files to {}", out.files.len(), a.out.display());
    let (lo, hi) = ldpm::math::bounding_box(&out.mesostructure.nodes.positions);
    if let Some(w) = ldpm::placement::resolution_warning(&lo, &hi, spec.d0) {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn print_run(out: &ldpm::lab::run::RunOutput) {
    let s = &out.summary;
    if let Some(c) = &s.curve {
        println!(
            "{}: peak stress {:.2} MPa at strain {:.3e}; initial modulus {:.0} MPa",
            s.test, c.peak_stress, c.strain_at_peak, c.initial_modulus
        );
    }
    if let Some(v) = &s.vibration {
        println!(
            "{}: first frequency {:.1} Hz (resolution {:.1} Hz); deflection at release {:.3e} mm",
            s.test, v.first_frequency_hz, v.frequency_resolution_hz, v.deflection_at_release
        );
    }
    let energy = s
        .curve
        .as_ref()
        .map(|c| c.max_energy_error)
        .or(s.vibration.as_ref().map(|v| v.max_energy_error))
        .unwrap_or(0.0);
    match (s.time_step, s.mass_scaling, &s.quasi_static) {
        (Some(dt), Some(ms), _) => println!(
            "{} nodes, {} facets, {} steps of {:.3e} s (mass scaling {}), max energy error {:.2e}, {:.1} s wall",
            s.nodes, s.facets, s.steps, dt, ms, energy, s.wall_seconds
        ),
        (_, _, Some(q)) => println!(
            "{} nodes, {} facets, {} quasi-static steps ({} Newton iterations, {} cuts) to strain {:.3e}, {:.1} s wall",
            s.nodes, s.facets, s.steps, q.newton_iterations, q.cuts, q.final_strain, s.wall_seconds
        ),
        _ => println!("{} nodes, {} facets, {} steps, {:.1} s wall", s.nodes, s.facets, s.steps, s.wall_seconds),
    }
    if let (Some(t), Some(f), Some(n)) = (s.target_time_step, s.added_mass_fraction, s.scaled_nodes)
    {
        println!(
            "selective mass scaling to {t:.3e} s: {n} nodes scaled, added mass {:.3} % of the total",
            100.0 * f
        );
    }
    for w in &out.warnings {
        eprintln!("warning: {w}");
    }
    println!("curve:    {}", out.curve_csv.display());
    println!("plot:     {}", out.curve_svg.display());
    println!("summary:  {}", out.summary_json.display());
    if let Some(c) = &out.crack_map {
        println!("cracks:   {}", c.display());
    }
    if let Some(pvd) = out.vtu_files.last() {
        // Two VTU files (nodes, facets) per frame, then the PVD.
        println!(
            "ParaView: {} ({} frames)",
            pvd.display(),
            (out.vtu_files.len() - 1) / 2
        );
    }
}

/// Runs a case file with a progress bar (stderr is a terminal) or progress lines (`--progress`
/// without a terminal), or silently.
fn run_with_progress(
    case: &Path,
    lines: bool,
    control: &ldpm::lab::run::RunControl,
) -> Result<ldpm::lab::run::RunOutput> {
    with_progress(lines, |sink| {
        ldpm::lab::run::run_case_file_controlled(case, sink, control)
    })
}

/// The stop request that SIGINT and SIGTERM set (a second signal exits at once with 130).
fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // Without a handler (e.g. one is already installed) the signals keep their default action.
    let _ = ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nldpm: stopping after this step (again to quit at once)");
    });
    stop
}

/// Calls `run` with a progress sink: a bar when stderr is a terminal, lines with `lines`,
/// none otherwise.
fn with_progress(
    lines: bool,
    run: impl FnOnce(Option<ldpm::lab::run::ProgressSink<'_>>) -> Result<ldpm::lab::run::RunOutput>,
) -> Result<ldpm::lab::run::RunOutput> {
    use ldpm::solver::ProgressReport;
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(1000);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{bar:40.cyan/blue} {percent:>3}% {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        let mut sink = |r: &ProgressReport| {
            bar.set_position((r.fraction * 1000.0).round() as u64);
            let eta = r.eta.map_or("?".to_string(), |e| format!("{e:.0} s"));
            bar.set_message(format!(
                "step {} · {:.0} steps/s · ETA {eta}",
                r.step, r.steps_per_second
            ));
            if r.finished {
                bar.finish_and_clear();
            }
        };
        let out = run(Some(&mut sink));
        bar.finish_and_clear();
        out
    } else if lines {
        // Lines for logs: at most one every 2 s, and the last one.
        let mut last = f64::NEG_INFINITY;
        let mut sink = |r: &ProgressReport| {
            if r.finished || r.elapsed - last >= 2.0 {
                last = r.elapsed;
                eprintln!("progress: {r}");
            }
        };
        run(Some(&mut sink))
    } else {
        run(None)
    }
}

/// Prints the cost estimate of a case file (stdout) and refuses it when its memory exceeds the
/// available memory (unless `no_memory_check`); warns about a run estimated above an hour and
/// about VTU output estimated above 2 GB.
fn estimate_run(path: &Path, no_memory_check: bool) -> Result<()> {
    use ldpm::lab::estimate;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let case = ldpm::lab::case::Case::from_toml(&text, path)?;
    let est = estimate::estimate_run(&case, &text, path)?;
    println!("estimate: {est}");
    if let (Some(need), false) = (est.memory_bytes, no_memory_check) {
        estimate::check_memory("this run", need, estimate::available_memory(), MEMORY_HINT)?;
    }
    if let Some(w) = est.long_run_warning() {
        eprintln!("warning: {w}");
    }
    if let Some(w) = ldpm::lab::warnings::output_size_warning(&case, &text, &est) {
        eprintln!("warning: {w}");
    }
    Ok(())
}

fn default_job() -> Result<()> {
    use ldpm::lab::case::Case;
    use ldpm::lab::run::{run_case_controlled, RunControl, DEFAULT_CASE};
    println!("ldpm default job: unconfined compression of a 50 mm cube (2026 benchmark concrete)");
    let path = Path::new("<default case>");
    let case = Case::from_toml(DEFAULT_CASE, path)?;
    // The demo replaces its own earlier output.
    let control = RunControl {
        overwrite: true,
        stop: Some(stop_on_signals()),
        ..RunControl::default()
    };
    let out = with_progress(false, |sink| {
        run_case_controlled(&case, DEFAULT_CASE, path, sink, &control)
    })?;
    print_run(&out);
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => default_job(),
        Some(Command::Generate(a)) => generate(&a),
        Some(Command::SingleTet(a)) => single_tet(&a),
        Some(Command::Run {
            case,
            progress,
            overwrite,
            no_memory_check,
            checkpoint_every,
            resume,
        }) => {
            estimate_run(&case, no_memory_check)?;
            use std::io::IsTerminal;
            let phases: Option<ldpm::lab::run::PhaseSink> =
                if progress || std::io::stderr().is_terminal() {
                    Some(std::sync::Arc::new(|r: &ldpm::specimen::PhaseReport| {
                        eprintln!("generation: {r}")
                    }))
                } else {
                    None
                };
            let control = ldpm::lab::run::RunControl {
                overwrite,
                stop: Some(stop_on_signals()),
                phases,
                checkpoint_every,
                resume,
            };
            let out = run_with_progress(&case, progress, &control)?;
            print_run(&out);
            if out.summary.status == "interrupted" {
                return Err(Error::Interrupted(format!(
                    "the run was interrupted at step {}; {} and {} hold it up to there",
                    out.summary.steps,
                    out.curve_csv.display(),
                    out.summary_json.display()
                )));
            }
            Ok(())
        }
        Some(Command::Workbench(WorkbenchCommand::Tessellate {
            particles,
            tets,
            d0,
            out,
            prefix,
        })) => {
            require_directory("--out", &out)?;
            let r = ldpm::io::workbench::retessellate(&particles, &tets, d0, &out, &prefix)?;
            println!(
                "{} nodes, {} tets, {} facets; Σ|V_tet| = {:.6e} mm³, Σ signed sub-volumes = {:.6e} mm³",
                r.nodes, r.tets, r.facets, r.tet_volume_sum, r.signed_volume_sum
            );
            println!(
                "wrote {} and {}",
                r.facets_path.display(),
                r.vertices_path.display()
            );
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let e: Error = e;
            eprintln!("error: {e}");
            if matches!(e, Error::Interrupted(_)) {
                ExitCode::from(130)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
