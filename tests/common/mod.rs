//! Shared test helpers: Kuhn-lattice boxes of any size with any facet law (zero-radius facets,
//! formulation §3.2 with r = 0), built on `tests/support/lattice.rs`.
#![allow(dead_code)]

#[path = "../support/lattice.rs"]
pub mod lattice;

use ldpm::law::FacetLaw;
use ldpm::math::Vec3;
use ldpm::mechanics::{Masses, Model, ModelOptions};

/// Nodes and tets of an `nx×ny×nz` box of cubes of edge `h` (mm), 6 Kuhn tets per cube. Nodes
/// off the planes z = 0 and z = nz·h are moved by up to `jitter·h` in x, y and z (z only for
/// nodes strictly inside in z; x and y only strictly inside in x and y, so the box keeps plane
/// faces).
pub fn kuhn_box(
    nx: usize,
    ny: usize,
    nz: usize,
    h: f64,
    jitter: f64,
    seed: u64,
) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    let (px, py, pz) = (nx + 1, ny + 1, nz + 1);
    let id = |i: usize, j: usize, k: usize| (i + px * (j + py * k)) as u32;
    let mut rng = lattice::Mix(seed);
    let mut pos = Vec::with_capacity(px * py * pz);
    for k in 0..pz {
        for j in 0..py {
            for i in 0..px {
                let mut p = Vec3::new(i as f64, j as f64, k as f64) * h;
                let inside = [(i, nx), (j, ny), (k, nz)].map(|(c, n)| c > 0 && c < n);
                for c in 0..3 {
                    let d = (2.0 * rng.next() - 1.0) * jitter * h;
                    if inside[c] && inside[2] {
                        p[c] += d;
                    }
                }
                pos.push(p);
            }
        }
    }
    let perms = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut tets = Vec::with_capacity(6 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for p in &perms {
                    let mut c = [i, j, k];
                    let mut t = [id(c[0], c[1], c[2]); 4];
                    for (s, &ax) in p.iter().enumerate() {
                        c[ax] += 1;
                        t[s + 1] = id(c[0], c[1], c[2]);
                    }
                    tets.push(t);
                }
            }
        }
    }
    (pos, tets)
}

/// A model with `law` on a [`kuhn_box`] (ρ = 2.4e-9 t/mm³, default options).
pub fn box_model<L: FacetLaw>(law: L, n: [usize; 3], h: f64, jitter: f64, seed: u64) -> Model<L> {
    let (pos, tets) = kuhn_box(n[0], n[1], n[2], h, jitter, seed);
    let facets = lattice::all_facets(&pos, &tets);
    let options = ModelOptions::default();
    let lumped = lattice::lumped_masses(&pos, &facets, options.density);
    Model::new(
        law,
        pos,
        tets,
        &facets,
        Masses {
            lumped,
            block: None,
        },
        options,
    )
    .expect("valid test model")
}

/// Nodes of `model` whose coordinate `axis` is within 1e-9 mm of `value`, ascending.
pub fn nodes_at<L: FacetLaw>(model: &Model<L>, axis: usize, value: f64) -> Vec<usize> {
    model
        .positions()
        .iter()
        .enumerate()
        .filter(|(_, p)| (p[axis] - value).abs() < 1e-9)
        .map(|(i, _)| i)
        .collect()
}

/// A specimen of the benchmark mix with `d0` (mm) and `da = 2·d0`: shape and sizes (mm) as in
/// `ldpm::domain::Shape::parse`.
pub fn small_spec(shape: &str, size: &[f64], d0: f64) -> ldpm::specimen::SpecimenSpec {
    let shape = ldpm::domain::Shape::parse(shape, size, None)
        .unwrap_or_else(|e| panic!("{shape} {size:?}: {e}"));
    with_shape(shape, d0)
}

/// [`small_spec`] of the STL or OBJ file `path`.
pub fn mesh_spec(path: std::path::PathBuf, d0: f64) -> ldpm::specimen::SpecimenSpec {
    with_shape(ldpm::domain::Shape::Mesh { path }, d0)
}

fn with_shape(shape: ldpm::domain::Shape, d0: f64) -> ldpm::specimen::SpecimenSpec {
    ldpm::specimen::SpecimenSpec {
        shape,
        d0,
        da: 2.0 * d0,
        ..ldpm::specimen::SpecimenSpec::benchmark_prism(1.0, 1.0, 1.0).unwrap()
    }
}
