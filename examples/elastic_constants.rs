//! E and ν of a generated cube of the 2026 benchmark concrete, by a quasi-static small-strain
//! compression between sliding platens, against the affine estimates of formulation §6.1.
//!
//! `cargo run --release --example elastic_constants -- [SIZE_MM] [SEED...]` (default 100 mm, seeds 1 2 3)

use ldpm::lab::elastic_constants::{affine_estimate, measure_elastic_constants};
use ldpm::law::Elastic;
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::SpecimenSpec;

fn main() -> ldpm::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let size: f64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(100.0);
    let seeds: Vec<u64> = if args.len() > 1 {
        args[1..].iter().filter_map(|s| s.parse().ok()).collect()
    } else {
        vec![1, 2, 3]
    };
    let (e0, alpha) = (60273.0, 0.25); // benchmark-2026 set
    let (ea, nua) = affine_estimate(e0, alpha);
    println!("affine estimate: E = {ea:.0} MPa, nu = {nua:.4}");
    println!("seed  particles  facets     E [MPa]  E/E_affine      nu  nu-nu_affine  iterations  seconds");
    for seed in seeds {
        let t = std::time::Instant::now();
        let spec = SpecimenSpec::benchmark_prism(size, size, size)?;
        let (meso, _) = Mesostructure::generate(&spec, seed)?;
        let c = measure_elastic_constants(&meso, Elastic::new(e0, alpha)?, 1e-4)?;
        println!(
            "{seed:4}  {:9}  {:6}  {:10.0}  {:10.4}  {:6.4}  {:+12.4}  {:10}  {:7.2}",
            meso.nodes.n_particles(),
            meso.facets.len(),
            c.young,
            c.young / ea,
            c.poisson,
            c.poisson - nua,
            c.iterations,
            t.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
