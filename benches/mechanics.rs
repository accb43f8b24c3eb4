//! Full internal-force evaluation (strains + e_V + law trial update + tractions + gather +
//! commit) on a ~158 000-facet model: a 13×13×13 Kuhn block of 4 mm cubes (13 182 tets) with
//! zero-radius facets and jittered interior nodes. Reported as facet updates per second
//! (criterion "elements"). Laws: `Elastic`, and `Ldpm2011` (2026 benchmark set) at a random
//! state of strain amplitude ≈ 3·σ_t/E0 (a mix of elastic, softening and compressive facets).
//!
//! Also one explicit leapfrog step (group `explicit`).
//!
//! `cargo bench --bench mechanics -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use ldpm::law::{Elastic, FacetLaw, Ldpm2011, Ldpm2011Params};
use ldpm::math::Vec6;
use ldpm::mechanics::ModelOptions;
use std::hint::black_box;

#[path = "../tests/support/lattice.rs"]
mod lattice;

fn bench_law<L: FacetLaw>(
    g: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    law: L,
    amplitude: f64,
    step_back: bool,
) {
    let mut model = lattice::box_model(law, [13, 13, 13], 4.0, 0.2, 1, ModelOptions::default());
    let nn = model.n_nodes();
    let nf = model.n_facets();
    let mut rng = lattice::Mix(3);
    let q: Vec<Vec6> = (0..nn)
        .map(|_| Vec6::from_fn(|_, _| (2.0 * rng.next() - 1.0) * amplitude))
        .collect();
    let mut f = vec![Vec6::zeros(); nn];
    // Load once and commit, so the measured updates start from a damaged history.
    model.internal_forces(&q, &mut f).unwrap();
    model.commit();
    let q2: Vec<Vec6> = q
        .iter()
        .map(|v| v * if step_back { 0.9 } else { 1.0 })
        .collect();
    g.throughput(Throughput::Elements(nf as u64));
    g.bench_function(format!("internal_forces_{nf}_facets_{name}"), |b| {
        b.iter(|| {
            // Trial update from the same committed state every time (revert keeps it fixed).
            model.internal_forces(black_box(&q2), &mut f).unwrap();
            model.revert();
            black_box(&f);
        })
    });
    // The law alone on the same strains, one thread: separates law cost from the rest.
    model.internal_forces(&q2, &mut f).unwrap();
    let strains: Vec<ldpm::law::FacetStrain> = (0..nf)
        .map(|k| ldpm::law::FacetStrain {
            e: model.strains()[k],
            e_v: model.tet_volumetric_strains()[model.facet_tet(k) as usize],
        })
        .collect();
    model.revert();
    let committed = model.committed_states().to_vec();
    let infos: Vec<_> = (0..nf).map(|k| *model.facet_info(k)).collect();
    let mut out = committed.clone();
    g.bench_function(format!("law_only_{nf}_facets_{name}_1thread"), |b| {
        b.iter(|| {
            for k in 0..nf {
                out[k] = model.law().update(&infos[k], &committed[k], &strains[k]);
            }
            black_box(&out);
        })
    });
    // The same through the batched `update_many` (what the internal-force loop calls).
    g.bench_function(format!("law_many_{nf}_facets_{name}_1thread"), |b| {
        b.iter(|| {
            model
                .law()
                .update_many(&infos, &committed, &strains, &mut out);
            black_box(&out);
        })
    });
}

/// One explicit leapfrog step (forces + commit + velocity/position update + energies) on the
/// same 158k-facet block, free vibration from random velocities.
fn explicit_step(c: &mut Criterion) {
    use ldpm::mechanics::BoundaryConditions;
    use ldpm::solver::{Explicit, ExplicitOptions};
    let mut g = c.benchmark_group("explicit");
    let mut model = lattice::box_model(
        Elastic::new(60273.0, 0.25).unwrap(),
        [13, 13, 13],
        4.0,
        0.2,
        1,
        ModelOptions::default(),
    );
    let nn = model.n_nodes();
    let nf = model.n_facets();
    let mut rng = lattice::Mix(5);
    let v0: Vec<Vec6> = (0..nn)
        .map(|_| Vec6::from_fn(|_, _| (2.0 * rng.next() - 1.0) * 10.0))
        .collect();
    let mut run = Explicit::new(
        &mut model,
        BoundaryConditions::new(),
        ExplicitOptions::default(),
    )
    .unwrap();
    run.set_initial(vec![Vec6::zeros(); nn], v0).unwrap();
    g.throughput(Throughput::Elements(nf as u64));
    g.bench_function(format!("step_{nf}_facets_elastic"), |b| {
        b.iter(|| run.step(&mut model, &mut ()).unwrap())
    });
    g.finish();
}

fn internal_forces(c: &mut Criterion) {
    let mut g = c.benchmark_group("mechanics");
    bench_law(
        &mut g,
        "elastic",
        Elastic::new(60273.0, 0.25).unwrap(),
        1e-3,
        false,
    );
    let p = Ldpm2011Params::benchmark_2026();
    let amp = 3.0 * p.sigma_t / p.e0 * 4.0; // strain ≈ amplitude / h
    bench_law(&mut g, "ldpm2011", Ldpm2011::new(p).unwrap(), amp, true);
    g.finish();
}

/// CPU time (s) of the calling thread, from `/proc/thread-self/schedstat` (Linux).
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(text.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

/// Total CPU time (s) of the worker threads of `pool`.
fn pool_cpu_s(pool: &rayon::ThreadPool) -> Option<f64> {
    pool.broadcast(|_| thread_cpu_s()).into_iter().sum()
}

/// Facet updates per CPU-second of the full internal-force evaluation, with 1 and 2 rayon
/// threads: robust to other load on the machine (which inflates wall times). Set
/// `LDPM_BENCH_CPU=0` to skip.
fn cpu_report(_: &mut Criterion) {
    if std::env::var("LDPM_BENCH_CPU").as_deref() == Ok("0") {
        return;
    }
    fn one<L: FacetLaw + Clone>(name: &str, law: L, amplitude: f64) {
        let mut model = lattice::box_model(law, [13, 13, 13], 4.0, 0.2, 1, ModelOptions::default());
        let nn = model.n_nodes();
        let nf = model.n_facets();
        let mut rng = lattice::Mix(3);
        let q: Vec<Vec6> = (0..nn)
            .map(|_| Vec6::from_fn(|_, _| (2.0 * rng.next() - 1.0) * amplitude))
            .collect();
        let mut f = vec![Vec6::zeros(); nn];
        model.internal_forces(&q, &mut f).unwrap();
        model.commit();
        let q2: Vec<Vec6> = q.iter().map(|v| v * 0.9).collect();
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let reps = 40;
            let (Some(c0), w0) = (pool_cpu_s(&pool), std::time::Instant::now()) else {
                return;
            };
            pool.install(|| {
                for _ in 0..reps {
                    model.internal_forces(black_box(&q2), &mut f).unwrap();
                    model.revert();
                }
            });
            let cpu = pool_cpu_s(&pool).unwrap_or(c0) - c0;
            let wall = w0.elapsed().as_secs_f64();
            {
                let n = (reps * nf) as f64;
                println!(
                    "cpu-time internal_forces {name} ({nf} facets, {threads} thread(s)): \
                     {:.3e} facet updates per CPU-second, {:.3e} per wall-second",
                    n / cpu,
                    n / wall
                );
            }
        }
        // Explicit steps from the displaced state (random q0, at rest): forces + commit +
        // update + energies per step.
        use ldpm::mechanics::BoundaryConditions;
        use ldpm::solver::{Explicit, ExplicitOptions};
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut m = model.clone();
            let mut run = Explicit::new(
                &mut m,
                BoundaryConditions::new(),
                ExplicitOptions::default(),
            )
            .unwrap();
            run.set_initial(q.clone(), vec![Vec6::zeros(); nn]).unwrap();
            let reps = 40;
            let (Some(c0), w0) = (pool_cpu_s(&pool), std::time::Instant::now()) else {
                return;
            };
            pool.install(|| {
                for _ in 0..reps {
                    run.step(&mut m, &mut ()).unwrap();
                }
            });
            let cpu = pool_cpu_s(&pool).unwrap_or(c0) - c0;
            let wall = w0.elapsed().as_secs_f64();
            let n = (reps * nf) as f64;
            println!(
                "cpu-time explicit step {name} ({nf} facets, {threads} thread(s)): \
                 {:.3e} facet updates per CPU-second, {:.3e} per wall-second",
                n / cpu,
                n / wall
            );
        }
    }
    one("elastic", Elastic::new(60273.0, 0.25).unwrap(), 1e-3);
    let p = Ldpm2011Params::benchmark_2026();
    let amp = 3.0 * p.sigma_t / p.e0 * 4.0;
    one("ldpm2011", Ldpm2011::new(p).unwrap(), amp);
}

criterion_group!(benches, internal_forces, explicit_step, cpu_report);
criterion_main!(benches);
