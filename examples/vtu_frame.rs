//! Size and write time of one VTU frame (the node file and the facet file of
//! [`ldpm::solver::VtuSeries`]) of the default job's specimen, a 50 mm cube of the 2026
//! benchmark concrete (seed 1), in each [`VtuEncoding`].
//!
//! The fields are synthetic and dense (every node displaced and rotated, every facet with
//! non-zero law fields and traction, full-precision reals): the least compressible frame, a
//! bound on the real ones, whose cracks are mostly closed.
//!
//! ```sh
//! cargo run --release --example vtu_frame [-- OUT_DIR]   # default OUT_DIR = target/vtu_frame
//! ```

use std::path::PathBuf;
use std::time::Instant;

use ldpm::io::vtu::{facets_grid, facets_grid_shared, particles_grid, FacetField, VtuEncoding};
use ldpm::math::Vec3;
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::SpecimenSpec;

fn main() -> ldpm::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/vtu_frame"), PathBuf::from);
    let spec = SpecimenSpec::benchmark_prism(50.0, 50.0, 50.0)?;
    let (meso, _) = Mesostructure::generate(&spec, 1)?;
    let (nn, nf) = (meso.nodes.len(), meso.facets.len());
    println!("{nn} nodes, {nf} facets");
    // Smooth fields with a pseudo-random ripple in the last digits.
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut ripple = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        1.0 + (s >> 11) as f64 / (1u64 << 53) as f64 * 1e-3
    };
    let u: Vec<Vec3> = meso
        .nodes
        .positions
        .iter()
        .map(|p| p * (-1e-3 * ripple()))
        .collect();
    let th: Vec<Vec3> = meso
        .nodes
        .positions
        .iter()
        .map(|p| p.cross(&Vec3::z()) * (1e-5 * ripple()))
        .collect();
    let w: Vec<f64> = (0..nf).map(|_| 1e-3 * ripple()).collect();
    let d: Vec<f64> = (0..nf).map(|_| 0.5 * ripple()).collect();
    let e: Vec<f64> = (0..nf).map(|_| 1e-2 * ripple()).collect();
    let t: Vec<Vec3> = meso
        .facets
        .iter()
        .map(|f| f.n * (-20.0 * ripple()))
        .collect();
    for enc in [
        VtuEncoding::Ascii,
        VtuEncoding::Binary,
        VtuEncoding::Compressed,
    ] {
        let mut times = Vec::new();
        let mut size = 0;
        for rep in 0..5 {
            let t0 = Instant::now();
            let mut g = particles_grid(&meso.nodes)?;
            g.point_vectors("displacement", &u)?;
            g.point_vectors("rotation", &th)?;
            let nodes = dir.join(format!("frame-{enc}-{rep}.vtu"));
            g.write_with(&nodes, enc)?;
            let fields = [
                ("crack_opening", FacetField::Scalar(&w)),
                ("damage", FacetField::Scalar(&d)),
                ("dissipated_energy", FacetField::Scalar(&e)),
                ("traction", FacetField::Vector(&t)),
            ];
            let facets = dir.join(format!("facets-{enc}-{rep}.vtu"));
            // As VtuSeries writes them: ASCII with a facet's own vertices, binary shared.
            let g = match enc {
                VtuEncoding::Ascii => facets_grid(&meso.facets, &fields)?,
                _ => facets_grid_shared(&meso.facets, &fields)?,
            };
            g.write_with(&facets, enc)?;
            times.push(t0.elapsed().as_secs_f64());
            size = std::fs::metadata(&nodes)
                .map_err(|e| ldpm::Error::io(&nodes, e))?
                .len()
                + std::fs::metadata(&facets)
                    .map_err(|e| ldpm::Error::io(&facets, e))?
                    .len();
        }
        times.sort_by(f64::total_cmp);
        println!(
            "{enc:>10}: {:.2} MB per frame, {:.1} ms per frame (median of 5; min {:.1} ms)",
            size as f64 / 1e6,
            1e3 * times[2],
            1e3 * times[0]
        );
    }
    Ok(())
}
