//! Explicit throughput as users get it: whole `ldpm run` solves (the library's
//! [`ldpm::lab::run_case`], the path of the command line: case parsing, Workbench import,
//! model, observers, curve rows, energy bookkeeping, summary) on a generated mesostructure of
//! at least 200 000 facets, for 1 and 2 threads, in facet updates per second.
//!
//! ```sh
//! cargo run --release --example run_throughput [-- [REPEATS] [LX,LY,LZ]]
//! ```
//!
//! The mesostructure (a LX × LY × LZ mm prism, default 120 × 120 × 200, of the 2026 benchmark
//! mix, seed 1: about 3 700 nodes and 218 000 facets) is generated once and written as
//! Workbench files into `target/run-throughput/` (the same files `ldpm generate` writes, so
//! `scripts/jax_side_by_side.sh` can run JAX-LDPM on them). Each measurement runs the imported
//! case twice, to `N1 = 200` and `N2 = 2000` steps of Δt = 1e-7 s (unconfined compression,
//! sliding platens, physical mass), and takes
//! `facets × (N2 − N1) / (t(N2) − t(N1))`, so the set-up (import, model, first summary) is
//! excluded. Every thread count is measured `REPEATS` times (default 3), interleaved; the
//! minimum, median and maximum are printed with the CPU model.

use std::path::{Path, PathBuf};
use std::time::Instant;

use ldpm::lab::case::Case;
use ldpm::lab::run::run_case;
use ldpm::law::Ldpm2011Params;
use ldpm::mesostructure::Mesostructure;
use ldpm::psd::MixDesign;
use ldpm::specimen::SpecimenSpec;

const DT: f64 = 1e-7;
const N1: usize = 200;
const N2: usize = 2000;

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

fn case_text(size: [f64; 3], wb: &Path, steps: usize, out: &Path) -> String {
    format!(
        "[specimen]\nshape = \"prism\"\nsize = [{}, {}, {}]\nworkbench = \"{}\"\nd0 = 6.0\n\n\
         [material]\npreset = \"benchmark-2026\"\n\n\
         [test]\nkind = \"unconfined-compression\"\nplatens = \"sliding\"\nvelocity = 50.0\n\
         ramp_time = 1e-5\nend_time = {:e}\n\n\
         [solver]\nkind = \"explicit\"\ntime_step = {DT:e}\nmass_scaling = 1.0\n\n\
         [output]\ndir = \"{}\"\nvtu_every = 0\n",
        size[0],
        size[1],
        size[2],
        wb.display(),
        steps as f64 * DT,
        out.display()
    )
}

/// Wall seconds of one whole run of `steps` steps and its facet count.
fn run(size: [f64; 3], wb: &Path, steps: usize, out: &Path) -> Result<(f64, usize), ldpm::Error> {
    let text = case_text(size, wb, steps, out);
    let path = Path::new("run-throughput.toml");
    let case = Case::from_toml(&text, path)?;
    let t = Instant::now();
    let r = run_case(&case, &text, path)?;
    let wall = t.elapsed().as_secs_f64();
    if r.summary.steps + 1 < steps {
        return Err(ldpm::Error::Invalid(format!(
            "the run made {} steps, expected {steps}",
            r.summary.steps
        )));
    }
    Ok((wall, r.summary.facets))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let repeats: usize = args.first().map(|a| a.parse()).transpose()?.unwrap_or(3);
    let size: [f64; 3] = match args.get(1) {
        Some(s) => {
            let v: Vec<f64> = s.split(',').map(str::parse).collect::<Result<_, _>>()?;
            [v[0], v[1], v[2]]
        }
        None => [120.0, 120.0, 200.0],
    };
    let root = PathBuf::from("target/run-throughput");
    let spec = SpecimenSpec {
        density: Ldpm2011Params::benchmark_2026().rho,
        mix: MixDesign::new(375.0, 0.4, 0.03)?,
        ..SpecimenSpec::benchmark_prism(size[0], size[1], size[2])?
    };
    let t = Instant::now();
    let (meso, _) = Mesostructure::generate(&spec, 1)?;
    let files = root.join("workbench");
    meso.write_workbench(&files, "ldpm")?;
    println!(
        "mesostructure {}×{}×{} mm: {} nodes, {} tets, {} facets (generated and written in \
         {:.1} s to {})",
        size[0],
        size[1],
        size[2],
        meso.nodes.positions.len(),
        meso.tets.len(),
        meso.facets.len(),
        t.elapsed().as_secs_f64(),
        files.display()
    );
    let wb = files.join("ldpm");
    println!("CPU: {} ({} logical CPUs)", cpu_model(), num_cpus());
    let mut rates: Vec<(usize, Vec<f64>)> = vec![(1, Vec::new()), (2, Vec::new())];
    for rep in 0..repeats {
        for (threads, list) in rates.iter_mut() {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(*threads)
                .build()?;
            let out = root.join(format!("out-{threads}"));
            let (t1, nf) = pool.install(|| run(size, &wb, N1, &out))?;
            let (t2, _) = pool.install(|| run(size, &wb, N2, &out))?;
            let rate = nf as f64 * (N2 - N1) as f64 / (t2 - t1);
            println!(
                "repeat {rep}, {threads} thread(s): {N1} steps {t1:.2} s, {N2} steps {t2:.2} s \
                 → {rate:.3e} facet updates/s"
            );
            list.push(rate);
        }
    }
    println!("facet updates per second (min / median / max of {repeats}):");
    let mut med = [0.0; 2];
    for (i, (threads, list)) in rates.iter_mut().enumerate() {
        list.sort_by(f64::total_cmp);
        med[i] = list[list.len() / 2];
        println!(
            "  {threads} thread(s): {:.3e} / {:.3e} / {:.3e}",
            list[0],
            med[i],
            list[list.len() - 1]
        );
    }
    println!("  2 threads / 1 thread (medians): {:.2}×", med[1] / med[0]);
    Ok(())
}

fn num_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
