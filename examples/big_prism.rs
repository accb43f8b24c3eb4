//! The large generation target of issue 3: a 200 × 200 × 200 mm prism with d0 = 2, da = 4 mm
//! (benchmark mix otherwise), generated and tessellated by `Mesostructure::generate`.
//! Prints the counts, the wall time and the peak resident memory (VmHWM).
//!
//! ```sh
//! cargo run --release --example big_prism [-- [SEED] [--phases]]
//! ```
//! Targets: < 60 s and < 4 GB peak memory.
//!
//! With `--phases` the same pipeline is also run layer by layer (placement, Delaunay, flat-tet
//! removal, tessellation, cells; the prism is convex, so this is exactly what `generate` does)
//! and the time and peak memory of every phase are printed (the peak is reset between phases
//! through `/proc/self/clear_refs`, Linux ≥ 4.0).

use std::time::Instant;

use ldpm::geometry::cells::Cells;
use ldpm::geometry::delaunay::{remove_flat_tets, Delaunay};
use ldpm::geometry::tessellation::tessellate;
use ldpm::mesostructure::Mesostructure;
use ldpm::placement;
use ldpm::psd::Fuller;
use ldpm::specimen::SpecimenSpec;

/// Peak resident set size (VmHWM) of this process, kB, from /proc/self/status (Linux only).
fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Current resident set size (VmRSS), kB.
fn rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Resets VmHWM to the current RSS (false where the kernel does not allow it).
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

fn gb(kb: Option<u64>) -> String {
    kb.map_or("?".into(), |k| format!("{:.2} GB", k as f64 * 1024.0 / 1e9))
}

/// Runs the pipeline of a convex specimen layer by layer, printing time and memory per phase.
fn phases(spec: &SpecimenSpec, seed: u64) -> Result<(), Box<dyn std::error::Error>> {
    let dom = spec.shape.domain()?;
    let dist = Fuller::new(spec.d0, spec.da, spec.fuller_exponent)?;
    let phase = |name: &str, t: Instant| {
        let peak = peak_rss_kb();
        println!(
            "  {name:<28} {:>7.2} s   peak {:>8}   after {:>8}",
            t.elapsed().as_secs_f64(),
            gb(peak),
            gb(rss_kb())
        );
        reset_peak();
    };
    println!("phases (seed {seed}):");
    let can_reset = reset_peak();
    let t = Instant::now();
    let (nodes, _) = placement::generate(dom.as_ref(), &dist, &spec.mix, &spec.placement, seed)?;
    phase("placement", t);
    let t = Instant::now();
    let dt = Delaunay::build(&nodes.positions)?;
    phase("Delaunay::build", t);
    let t = Instant::now();
    let (tets, _) = remove_flat_tets(&nodes.positions, dt.tets(), 1e-12, false);
    drop(dt);
    phase("remove_flat_tets (+ drop)", t);
    let t = Instant::now();
    let facets = tessellate(&nodes, &tets, spec.normal)?;
    phase("tessellate", t);
    let t = Instant::now();
    let cells = Cells::compute(&nodes.positions, &facets, spec.density)?;
    phase("Cells::compute", t);
    println!(
        "  {} tets, {} facets, cell volume {:.6e} mm^3{}",
        tets.len(),
        facets.len(),
        cells.total_volume(),
        if can_reset {
            ""
        } else {
            " (peaks not reset: /proc/self/clear_refs not writable)"
        }
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut seed: u64 = 7;
    let mut by_phase = false;
    for a in std::env::args().skip(1) {
        if a == "--phases" {
            by_phase = true;
        } else {
            seed = a.parse().map_err(|e| format!("seed {a:?}: {e}"))?;
        }
    }
    let spec = SpecimenSpec {
        d0: 2.0,
        da: 4.0,
        ..SpecimenSpec::benchmark_prism(200.0, 200.0, 200.0)?
    };
    let t = std::time::Instant::now();
    let (meso, summary) = Mesostructure::generate(&spec, seed)?;
    let secs = t.elapsed().as_secs_f64();
    let m = &summary.mesostructure;
    println!("prism 200 x 200 x 200 mm, d0 = 2, da = 4 mm, seed {seed}");
    println!(
        "nodes {} (surface {}, particles {}), tets {}, facets {}",
        m.nodes, m.surface_nodes, m.particles, m.tets, m.facets
    );
    println!(
        "tet volume sum {:.6e} mm^3 (domain 8e6), cell volume sum {:.6e} mm^3",
        m.tet_volume_sum, m.cell_volume_sum
    );
    println!("Mesostructure::generate: {secs:.2} s");
    let facet_bytes = std::mem::size_of_val(meso.facets.as_slice());
    println!(
        "facets: {} x {} B = {:.2} GB",
        meso.facets.len(),
        std::mem::size_of::<ldpm::geometry::Facet>(),
        facet_bytes as f64 / 1e9
    );
    match peak_rss_kb() {
        Some(kb) => println!("peak RSS (VmHWM) {:.2} GB", kb as f64 * 1024.0 / 1e9),
        None => println!("peak RSS: /proc/self/status not available"),
    }
    if by_phase {
        drop(meso);
        phases(&spec, seed)?;
    }
    Ok(())
}
