//! Delaunay throughput: uniform random points in the unit cube (points/s), and an LDPM-like
//! degenerate box (grid of surface nodes on the faces + random interior points).
//!
//! `cargo bench --bench delaunay -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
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

/// CPU time of the calling thread in seconds (Linux `/proc/thread-self/schedstat`), so that the
/// throughput can be read on a loaded machine where wall-clock samples are inflated.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Prints points/s per thread-CPU-second for a few builds (set `LDPM_BENCH_CPU=0` to skip).
fn cpu_report() {
    if std::env::var("LDPM_BENCH_CPU").as_deref() == Ok("0") {
        return;
    }
    for (name, pts, reps) in [
        ("random_cube/10000", random_cube(10_000, 1), 20),
        ("random_cube/100000", random_cube(100_000, 1), 5),
        ("random_cube/1000000", random_cube(1_000_000, 1), 1),
        ("ldpm_box/59602", ldpm_box(50_000), 5),
    ] {
        let (Some(c0), w0) = (thread_cpu_s(), std::time::Instant::now()) else {
            return;
        };
        let mut ntets = 0;
        for _ in 0..reps {
            ntets = black_box(Delaunay::build(&pts).unwrap().tets().len());
        }
        let cpu = thread_cpu_s().unwrap_or(c0) - c0;
        let wall = w0.elapsed().as_secs_f64();
        let n = (pts.len() * reps) as f64;
        println!(
            "cpu-time {name}: {ntets} tets, {:.0} points/s per CPU-second ({:.0} points/s wall)",
            n / cpu,
            n / wall
        );
    }
}

criterion_group!(benches, bench);

fn main() {
    cpu_report();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
