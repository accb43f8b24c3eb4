//! Particle generation benches (formulation §1–2): the 2026 benchmark prism and a large prism.
//!
//! `cargo bench --bench generation -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use ldpm::domain::Prism;
use ldpm::placement::{generate, PlacementOptions};
use ldpm::psd::{Fuller, MixDesign};
use std::hint::black_box;

fn mix() -> MixDesign {
    MixDesign::new(375.0, 0.4, 0.03).expect("benchmark mix")
}

/// 100 × 100 × 200 mm, d0 = 6, da = 12, n_F = 0.5, seed 7 (≈ 1450 particles).
fn benchmark_prism(c: &mut Criterion) {
    let dom = Prism::new(100.0, 100.0, 200.0).expect("prism");
    let f = Fuller::new(6.0, 12.0, 0.5).expect("fuller");
    let mix = mix();
    let opts = PlacementOptions::default();
    c.bench_function("generate prism 100x100x200 d0=6 da=12", |b| {
        b.iter(|| generate(black_box(&dom), &f, &mix, &opts, 7).expect("generation"))
    });
}

/// 200 × 200 × 200 mm, d0 = 2, da = 4 (≈ 1.6e5 particles), measured with 10 samples.
fn large_prism(c: &mut Criterion) {
    let dom = Prism::new(200.0, 200.0, 200.0).expect("prism");
    let f = Fuller::new(2.0, 4.0, 0.5).expect("fuller");
    let mix = mix();
    let opts = PlacementOptions::default();
    let mut g = c.benchmark_group("large");
    g.sample_size(10);
    g.bench_function("generate prism 200^3 d0=2 da=4", |b| {
        b.iter(|| generate(black_box(&dom), &f, &mix, &opts, 7).expect("generation"))
    });
    g.finish();
}

criterion_group!(benches, benchmark_prism, large_prism);
criterion_main!(benches);
