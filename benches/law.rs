//! The facet-law update alone over a mix of elastic, softening and compressive states.
//!
//! `cargo bench --bench law -- --warm-up-time 1 --measurement-time 3`; criterion reports
//! elements/s = facet updates per second on one core.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ldpm::law::{FacetInfo, FacetLaw, FacetStrain, Ldpm2011, Ldpm2011Params, Ldpm2011State};
use std::hint::black_box;

const N: usize = 4096;

/// Committed states and next strains: a third elastic tension/shear, a third softening in
/// tension-shear, a third in compression with friction (some on the cap, some slipping).
fn mix(law: &Ldpm2011) -> (Vec<FacetInfo>, Vec<Ldpm2011State>, Vec<FacetStrain>) {
    let mut infos = Vec::with_capacity(N);
    let mut states = Vec::with_capacity(N);
    let mut strains = Vec::with_capacity(N);
    for i in 0..N {
        let f = (i as f64 * 0.618_033_988_75).fract();
        let ell = 5.0 + 20.0 * f;
        let info = FacetInfo {
            length: ell,
            area: 1.0,
        };
        let (e_old, e_new, ev_scale) = match i % 3 {
            0 => (
                [2e-5 * f, 1e-5, -1e-5 * f],
                [3e-5 * f, 1.2e-5, -1.1e-5 * f],
                0.0,
            ),
            1 => (
                [2e-4 + 1e-4 * f, 1e-4 * f, 5e-5],
                [2.1e-4 + 1e-4 * f, 1.1e-4 * f, 5e-5],
                0.0,
            ),
            _ => (
                [-4e-3 * f, 1e-3 * f, 2e-3],
                [-4.1e-3 * f, 1.1e-3 * f, 2.05e-3],
                1.0 / 1.5,
            ),
        };
        let st = law.update(
            &info,
            &Ldpm2011State::default(),
            &FacetStrain {
                e: e_old,
                e_v: e_old[0] * ev_scale,
            },
        );
        infos.push(info);
        states.push(st);
        strains.push(FacetStrain {
            e: e_new,
            e_v: e_new[0] * ev_scale,
        });
    }
    (infos, states, strains)
}

fn bench_law(c: &mut Criterion) {
    let law = Ldpm2011::new(Ldpm2011Params::cusatis2011_sec3()).unwrap();
    let (infos, states, strains) = mix(&law);
    let mut out = vec![Ldpm2011State::default(); N];
    let mut g = c.benchmark_group("law");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function(BenchmarkId::new("ldpm2011_update_mix", N), |b| {
        b.iter(|| {
            for i in 0..N {
                out[i] = law.update(&infos[i], &states[i], &strains[i]);
            }
            black_box(&mut out);
        })
    });
    // The same mix through the batched `update_many` (bit-identical; overlaps the
    // transcendental chains of different tension facets).
    g.bench_function(BenchmarkId::new("ldpm2011_update_many_mix", N), |b| {
        b.iter(|| {
            law.update_many(&infos, &states, &strains, &mut out);
            black_box(&mut out);
        })
    });
    for (name, k) in [("elastic", 0usize), ("softening", 1), ("compression", 2)] {
        let idx: Vec<usize> = (0..N).filter(|i| i % 3 == k).collect();
        g.throughput(Throughput::Elements(idx.len() as u64));
        g.bench_function(
            BenchmarkId::new(format!("ldpm2011_update_{name}"), idx.len()),
            |b| {
                b.iter(|| {
                    for &i in &idx {
                        out[i] = law.update(&infos[i], &states[i], &strains[i]);
                    }
                    black_box(&mut out);
                })
            },
        );
        let (bi, bs, be): (Vec<_>, Vec<_>, Vec<_>) = (
            idx.iter().map(|&i| infos[i]).collect(),
            idx.iter().map(|&i| states[i]).collect(),
            idx.iter().map(|&i| strains[i]).collect(),
        );
        let mut bo = vec![Ldpm2011State::default(); idx.len()];
        g.bench_function(
            BenchmarkId::new(format!("ldpm2011_update_many_{name}"), idx.len()),
            |b| {
                b.iter(|| {
                    law.update_many(&bi, &bs, &be, &mut bo);
                    black_box(&mut bo);
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench_law);
criterion_main!(benches);
