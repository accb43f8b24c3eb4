//! One elastic quasi-static solve (stiffness assembly + sparse Cholesky with its symbolic
//! analysis + solve + the residual check) of a ~158 000-facet model: the 13×13×13 Kuhn block of
//! 4 mm cubes of `benches/mechanics.rs` (2 744 nodes, 16 464 DOFs), bottom face fixed, top face
//! pulled by 0.001 mm. A fresh solver is built in every iteration, so nothing is reused.
//!
//! `cargo bench --bench quasi_static -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use ldpm::mechanics::{BoundaryConditions, Dof, History};
use ldpm::solver::quasi_static::{Control, QuasiStatic, QuasiStaticOptions};
use std::hint::black_box;

#[path = "../tests/support/lattice.rs"]
mod lattice;

fn elastic_solve(c: &mut Criterion) {
    let n = 13;
    let h = 4.0;
    let model = lattice::elastic_block(n, h, 0.2, 1);
    let nf = model.n_facets();
    let mut bcs = BoundaryConditions::new();
    for (i, p) in model.positions().iter().enumerate() {
        if p.z.abs() < 1e-9 {
            bcs.fix_node(i as u32);
        } else if (p.z - n as f64 * h).abs() < 1e-9 {
            bcs.displacement(i as u32, Dof::Uz, History::Linear { rate: 0.001 });
        }
    }
    {
        // One run outside the timing loop, for the breakdown printed with the results.
        let t0 = std::time::Instant::now();
        let mut m = model.clone();
        let mut qs = QuasiStatic::new(
            &mut m,
            bcs.clone(),
            Control::LoadFactor,
            QuasiStaticOptions::default(),
        )
        .unwrap();
        let setup = t0.elapsed().as_secs_f64();
        let s = qs.advance(&mut m, 1.0).unwrap();
        eprintln!(
            "{} nodes, {nf} facets: setup (pattern, free system, first evaluation) {:.3} s; step \
             {:.3} s = assembly {:.3} s + factorisation and solves {:.3} s + rest; {} \
             evaluations, {} factorisations ({:?})",
            model.n_nodes(),
            setup,
            s.wall_time,
            s.assembly_time,
            s.linear_time,
            s.evaluations,
            s.factorizations,
            s.factor
        );
    }
    let mut g = c.benchmark_group("quasi_static");
    g.sample_size(10);
    g.bench_function(format!("elastic_solve_{nf}_facets"), |b| {
        b.iter(|| {
            let mut m = model.clone();
            let mut qs = QuasiStatic::new(
                &mut m,
                bcs.clone(),
                Control::LoadFactor,
                QuasiStaticOptions::default(),
            )
            .unwrap();
            let s = qs.advance(&mut m, 1.0).unwrap();
            assert_eq!(s.iterations, 1);
            black_box(s.reactions.len())
        })
    });
    g.finish();
}

criterion_group!(benches, elastic_solve);
criterion_main!(benches);
