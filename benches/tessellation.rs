//! Tessellation and cell throughput on a structured mesh: a 16×16×16 grid of 10 mm cubes, each
//! split into 6 Kuhn tets (24 576 tets, 294 912 facets), random-looking deterministic diameters.
//!
//! Run: `cargo bench --bench tessellation -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use ldpm::geometry::cells::Cells;
use ldpm::geometry::tessellation::tessellate;
use ldpm::geometry::FacetNormal;
use ldpm::math::Vec3;
use ldpm::nodes::NodeSet;

fn mesh(n: usize, h: f64) -> (NodeSet, Vec<[u32; 4]>) {
    let id = |i: usize, j: usize, k: usize| (i * (n + 1) * (n + 1) + j * (n + 1) + k) as u32;
    let mut positions = Vec::new();
    let mut diameters = Vec::new();
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                positions.push(Vec3::new(i as f64, j as f64, k as f64) * h);
                diameters.push(h * (0.3 + 0.05 * ((i * 7 + j * 13 + k * 29) % 9) as f64));
            }
        }
    }
    let mut tets = Vec::new();
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                for p in perms {
                    let mut c = [0usize; 3];
                    let mut t = [id(i, j, k); 4];
                    for s in 0..3 {
                        c[p[s]] = 1;
                        t[s + 1] = id(i + c[0], j + c[1], k + c[2]);
                    }
                    tets.push(t);
                }
            }
        }
    }
    let nodes = NodeSet {
        positions,
        diameters,
        n_surface: 0,
        d0: 3.0,
    };
    (nodes, tets)
}

fn bench(c: &mut Criterion) {
    let (nodes, tets) = mesh(16, 10.0);
    let facets = tessellate(&nodes, &tets, FacetNormal::Projected).unwrap();
    let mut g = c.benchmark_group("tessellation");
    g.sample_size(10);
    g.bench_function("tessellate_24576_tets", |b| {
        b.iter(|| tessellate(&nodes, &tets, FacetNormal::Projected).unwrap())
    });
    g.bench_function("cells_294912_facets", |b| {
        b.iter(|| Cells::compute(&nodes.positions, &facets, 2.4e-9).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
