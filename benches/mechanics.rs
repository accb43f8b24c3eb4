//! Full internal-force evaluation (strains + e_V + law + gather + commit) on a ~158 000-facet
//! model: a 13×13×13 Kuhn block of 4 mm cubes (13 182 tets) with zero-radius facets and jittered
//! interior nodes. Reported as facet updates per second (criterion "elements").
//!
//! `cargo bench --bench mechanics -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ldpm::math::Vec6;
use std::hint::black_box;

#[path = "../tests/support/lattice.rs"]
mod lattice;

fn internal_forces(c: &mut Criterion) {
    let mut model = lattice::elastic_block(13, 4.0, 0.2, 1);
    let nn = model.n_nodes();
    let nf = model.n_facets();
    let mut rng = lattice::Mix(3);
    let q: Vec<Vec6> = (0..nn)
        .map(|_| Vec6::from_fn(|_, _| (2.0 * rng.next() - 1.0) * 1e-3))
        .collect();
    let mut f = vec![Vec6::zeros(); nn];
    let mut g = c.benchmark_group("mechanics");
    g.throughput(Throughput::Elements(nf as u64));
    g.bench_function(format!("internal_forces_{nf}_facets_elastic"), |b| {
        b.iter(|| {
            model.internal_forces(black_box(&q), &mut f).unwrap();
            model.commit();
            black_box(&f);
        })
    });
    g.finish();
}

criterion_group!(benches, internal_forces);
criterion_main!(benches);
