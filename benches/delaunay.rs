//! Delaunay throughput: uniform random points in the unit cube (points/s), and an LDPM-like
//! degenerate box (grid of surface nodes on the faces + random interior points).
//!
//! `cargo bench --bench delaunay -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ldpm::geometry::delaunay::Delaunay;
use ldpm::math::Vec3;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::hint::black_box;

fn random_cube(n: usize, seed: u64) -> Vec<Vec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()))
        .collect()
}

/// Box 100 × 100 × 100 mm with face nodes on a 2.5 mm grid and `n_in` random interior points.
fn ldpm_box(n_in: usize) -> Vec<Vec3> {
    let n = 40usize;
    let h = 2.5;
    let mut pts = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                if i == 0 || j == 0 || k == 0 || i == n || j == n || k == n {
                    pts.push(Vec3::new(h * i as f64, h * j as f64, h * k as f64));
                }
            }
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..n_in {
        pts.push(Vec3::new(
            1.0 + 98.0 * rng.random::<f64>(),
            1.0 + 98.0 * rng.random::<f64>(),
            1.0 + 98.0 * rng.random::<f64>(),
        ));
    }
    pts
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("delaunay_random_cube");
    g.sample_size(10);
    for n in [10_000usize, 100_000] {
        let pts = random_cube(n, 1);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, pts| {
            b.iter(|| black_box(Delaunay::build(pts).unwrap().tets().len()))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("delaunay_ldpm_box");
    g.sample_size(10);
    let pts = ldpm_box(50_000);
    g.throughput(Throughput::Elements(pts.len() as u64));
    g.bench_with_input(BenchmarkId::from_parameter(pts.len()), &pts, |b, pts| {
        b.iter(|| black_box(Delaunay::build(pts).unwrap().tets().len()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
