//! The one-call pipeline (`Mesostructure::generate`): particles, surface nodes, placement,
//! Delaunay, tessellation and cells of the 2026 benchmark prism.
//!
//! `cargo bench --bench pipeline -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use ldpm::mesostructure::Mesostructure;
use ldpm::specimen::SpecimenSpec;
use std::hint::black_box;

/// 100 × 100 × 200 mm prism, benchmark mix d0 = 6, da = 12 mm, seed 7 (issue 3: < 0.5 s).
fn benchmark_prism(c: &mut Criterion) {
    let spec = SpecimenSpec::benchmark_prism(100.0, 100.0, 200.0).expect("benchmark spec");
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    g.bench_function("generate+tessellate prism 100x100x200 d0=6 da=12", |b| {
        b.iter(|| Mesostructure::generate(black_box(&spec), 7).expect("generation"))
    });
    g.finish();
}

criterion_group!(benches, benchmark_prism);
criterion_main!(benches);
