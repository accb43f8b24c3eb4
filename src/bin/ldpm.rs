//! `ldpm`: the command-line front end of the ldpm library.
//!
//! Thin by design: parse arguments, call the library, print a summary. Every error is one line
//! on stderr and a non-zero exit status.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use ldpm::geometry::FacetNormal;
use ldpm::lab::generate::run_generate;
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
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// prism | cylinder | dogbone | notched-prism | mesh
    #[arg(long, default_value = "prism")]
    shape: String,
    /// Sizes in mm: prism LX,LY,LZ; cylinder D,H; dogbone W,H,T,G,w; notched-prism LX,LY,LZ,b,a.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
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
}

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
    Ok(SpecimenSpec {
        shape: a.shape.clone(),
        size: a.size.clone(),
        mesh: a.mesh.clone(),
        d0: a.d0,
        da: a.da,
        fuller_exponent: a.fuller,
        mix: MixDesign::new(a.cement, a.wc, a.air)?,
        placement: PlacementOptions {
            gap_coefficient: a.gap,
            surface_spacing: a.spacing,
            skip_on_failure: a.skip_unplaced,
            ..PlacementOptions::default()
        },
        density: a.density,
        normal: FacetNormal::Projected,
    })
}

fn generate(a: &GenerateArgs) -> Result<()> {
    let spec = spec_from(a)?;
    let out = run_generate(&spec, a.seed, &a.out, &a.prefix)?;
    let s = &out.summary;
    println!(
        "{} particles, {} surface nodes, {} tets, {} facets in {:.2} s",
        s.particles, s.surface_nodes, s.tets, s.facets, s.seconds
    );
    println!(
        "aggregate volume {:.0} of {:.0} mm³ targeted; specimen {:.0} mm³, tets {:.0} mm³",
        s.placed_aggregate_volume, s.target_aggregate_volume, s.specimen_volume, s.tet_volume_sum
    );
    println!("wrote {} files to {}", out.files.len(), a.out.display());
    Ok(())
}

fn default_job() -> Result<()> {
    let dir = Path::new("ldpm-out");
    println!(
        "ldpm default job: mesostructure of the 2026 benchmark prism 100×100×200 mm (6–12 mm mix)"
    );
    let spec = SpecimenSpec::benchmark_prism(100.0, 100.0, 200.0)?;
    let out = run_generate(&spec, 7, dir, "ldpm")?;
    let s = &out.summary;
    println!(
        "{} particles, {} surface nodes, {} tets, {} facets in {:.2} s",
        s.particles, s.surface_nodes, s.tets, s.facets, s.seconds
    );
    for f in &out.files {
        println!("  {}", f.display());
    }
    Ok(())
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => default_job(),
        Some(Command::Generate(a)) => generate(&a),
        Some(Command::Workbench(WorkbenchCommand::Tessellate {
            particles,
            tets,
            d0,
            out,
            prefix,
        })) => {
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
            ExitCode::FAILURE
        }
    }
}
