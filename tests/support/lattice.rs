//! Test support: small LDPM-like models built by hand (no tessellation needed).
//!
//! A Kuhn (Freudenthal) subdivision of an `n×n×n` block of cubes into 6 tets per cube, optionally
//! with jittered interior nodes; zero-radius facets (edge midpoint, face centroid, tet centroid,
//! formulation §3.2 with r = 0); cell masses from the sub-tets of §5.2; and a tiny elastic law.
#![allow(dead_code)]

use ldpm::geometry::{Facet, FACET_EDGES, FACET_OPPOSITE};
use ldpm::law::{FacetInfo, FacetLaw, FacetStrain};
use ldpm::math::{Vec3, Vec6};
use ldpm::mechanics::{Masses, Model, ModelOptions};

/// Linear elastic facets `σ = diag(E_N, E_T, E_T) e` (formulation §6.1), for tests only.
#[derive(Clone, Copy, Debug)]
pub struct TestElastic {
    pub en: f64,
    pub et: f64,
}

/// State of [`TestElastic`]: the strain and traction.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct TestElasticState {
    pub e: [f64; 3],
    pub s: [f64; 3],
}

impl FacetLaw for TestElastic {
    type State = TestElasticState;
    fn update(&self, _: &FacetInfo, _: &Self::State, strain: &FacetStrain) -> Self::State {
        let e = strain.e;
        TestElasticState {
            e,
            s: [self.en * e[0], self.et * e[1], self.et * e[2]],
        }
    }
    fn traction(state: &Self::State) -> Vec3 {
        Vec3::new(state.s[0], state.s[1], state.s[2])
    }
    fn elastic_moduli(&self) -> (f64, f64) {
        (self.en, self.et)
    }
}

/// A deterministic pseudo-random generator (SplitMix64), to avoid depending on rand's API.
pub struct Mix(pub u64);
impl Mix {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Nodes and tets of an `n×n×n` cube block of edge `h` (mm), 6 Kuhn tets per cube. Interior
/// nodes are moved by up to `jitter·h` in each direction.
pub fn kuhn_block(n: usize, h: f64, jitter: f64, seed: u64) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    kuhn_box([n, n, n], h, jitter, seed)
}

/// As [`kuhn_block`] for `n[0]×n[1]×n[2]` cubes.
pub fn kuhn_box(n: [usize; 3], h: f64, jitter: f64, seed: u64) -> (Vec<Vec3>, Vec<[u32; 4]>) {
    let np = [n[0] + 1, n[1] + 1, n[2] + 1];
    let id = |i: usize, j: usize, k: usize| (i + np[0] * (j + np[1] * k)) as u32;
    let mut rng = Mix(seed);
    let mut pos = Vec::with_capacity(np[0] * np[1] * np[2]);
    for k in 0..np[2] {
        for j in 0..np[1] {
            for i in 0..np[0] {
                let mut p = Vec3::new(i as f64, j as f64, k as f64) * h;
                let c = [i, j, k];
                let interior = (0..3).all(|a| c[a] > 0 && c[a] < n[a]);
                if interior && jitter > 0.0 {
                    for a in 0..3 {
                        p[a] += (2.0 * rng.next() - 1.0) * jitter * h;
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
    let mut tets = Vec::with_capacity(6 * n[0] * n[1] * n[2]);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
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

/// Any unit vector orthogonal to `n`, and `l = n × m` (deterministic).
pub fn completion(n: &Vec3) -> (Vec3, Vec3) {
    let t = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let m = (t - n * n.dot(&t)).normalize();
    (m, n.cross(&m))
}

/// The 12 zero-radius facets of a tet (vertices `x`, global node ids `nodes`), Workbench order.
pub fn zero_radius_facets(x: &[Vec3; 4], tet: u32, nodes: [u32; 4]) -> [Facet; 12] {
    let tp = (x[0] + x[1] + x[2] + x[3]) / 4.0;
    std::array::from_fn(|k| {
        let [a, b] = FACET_EDGES[k];
        let opp = FACET_OPPOSITE[k];
        let c = (0..4).find(|&v| v != a && v != b && v != opp).unwrap();
        let e = (x[a] + x[b]) / 2.0;
        let f = (x[a] + x[b] + x[c]) / 3.0;
        let edge = x[b] - x[a];
        let mut v = [tp, f, e];
        if (f - tp).cross(&(e - tp)).dot(&edge) < 0.0 {
            v = [tp, e, f];
        }
        let cr = (v[1] - v[0]).cross(&(v[2] - v[0]));
        let area = 0.5 * cr.norm();
        let nf = cr.normalize();
        let n = edge.normalize();
        let (m, l) = completion(&n);
        let sub = |p: &Vec3| (v[0] - p).dot(&(v[1] - p).cross(&(v[2] - p))) / 6.0;
        Facet {
            tet,
            nodes: [nodes[a], nodes[b]],
            vertices: v,
            centroid: (v[0] + v[1] + v[2]) / 3.0,
            area,
            projected_area: area * nf.dot(&n).abs(),
            triangle_normal: nf,
            n,
            m,
            l,
            length: edge.norm(),
            sub_volumes: [sub(&x[a]), -sub(&x[b])],
        }
    })
}

/// Lumped cell masses diag(M) of §5.2 (sub-tets (x_N, P1, P2, P3) of every facet).
pub fn lumped_masses(pos: &[Vec3], facets: &[Facet], rho: f64) -> Vec<Vec6> {
    let mut m = vec![Vec6::zeros(); pos.len()];
    for f in facets {
        for &node in &f.nodes {
            let xn = pos[node as usize];
            let d = f.vertices.map(|p| p - xn);
            let vs = d[0].dot(&d[1].cross(&d[2])).abs() / 6.0;
            let ms = rho * vs;
            let sd = d[0] + d[1] + d[2];
            let r = (d[0] * d[0].transpose()
                + d[1] * d[1].transpose()
                + d[2] * d[2].transpose()
                + sd * sd.transpose())
                * (ms / 20.0);
            let tr = r.trace();
            let mm = &mut m[node as usize];
            for c in 0..3 {
                mm[c] += ms;
                mm[3 + c] += tr - r[(c, c)];
            }
        }
    }
    m
}

/// Facets of all tets of a node/tet set.
pub fn all_facets(pos: &[Vec3], tets: &[[u32; 4]]) -> Vec<Facet> {
    let mut out = Vec::with_capacity(12 * tets.len());
    for (t, tet) in tets.iter().enumerate() {
        let x = tet.map(|v| pos[v as usize]);
        out.extend_from_slice(&zero_radius_facets(&x, t as u32, *tet));
    }
    out
}

/// An elastic model on a Kuhn block (E0 = 30 GPa, α = 0.25, ρ = 2.4e-9 t/mm³).
pub fn elastic_block(n: usize, h: f64, jitter: f64, seed: u64) -> Model<TestElastic> {
    elastic_block_with(n, h, jitter, seed, ModelOptions::default())
}

/// As [`elastic_block`] with given options.
pub fn elastic_block_with(
    n: usize,
    h: f64,
    jitter: f64,
    seed: u64,
    options: ModelOptions,
) -> Model<TestElastic> {
    elastic_box([n, n, n], h, jitter, seed, options)
}

/// An elastic model on an `n[0]×n[1]×n[2]` Kuhn box.
pub fn elastic_box(
    n: [usize; 3],
    h: f64,
    jitter: f64,
    seed: u64,
    options: ModelOptions,
) -> Model<TestElastic> {
    let (pos, tets) = kuhn_box(n, h, jitter, seed);
    elastic_model(pos, tets, options)
}

/// An elastic model (E_N = 30 000, E_T = 7 500 MPa; zero-radius facets, lumped §5.2 masses) on
/// given node positions (mm) and tets.
pub fn elastic_model(
    pos: Vec<Vec3>,
    tets: Vec<[u32; 4]>,
    options: ModelOptions,
) -> Model<TestElastic> {
    let facets = all_facets(&pos, &tets);
    let lumped = lumped_masses(&pos, &facets, options.density);
    let law = TestElastic {
        en: 30_000.0,
        et: 0.25 * 30_000.0,
    };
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

/// A model with any law on an `n[0]×n[1]×n[2]` Kuhn box (zero-radius facets, §5.2 masses).
pub fn box_model<L: FacetLaw>(
    law: L,
    n: [usize; 3],
    h: f64,
    jitter: f64,
    seed: u64,
    options: ModelOptions,
) -> Model<L> {
    let (pos, tets) = kuhn_box(n, h, jitter, seed);
    let facets = all_facets(&pos, &tets);
    let lumped = lumped_masses(&pos, &facets, options.density);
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

/// Full 6×6 cell mass blocks of §5.2, `[[m I, −[S]×], [[S]×, J]]` about each node.
pub fn block_masses(pos: &[Vec3], facets: &[Facet], rho: f64) -> Vec<ldpm::math::Mat6> {
    let mut out = vec![ldpm::math::Mat6::zeros(); pos.len()];
    for f in facets {
        for &node in &f.nodes {
            let xn = pos[node as usize];
            let d = f.vertices.map(|p| p - xn);
            let vs = d[0].dot(&d[1].cross(&d[2])).abs() / 6.0;
            let ms = rho * vs;
            let sd = d[0] + d[1] + d[2];
            let s = sd * (ms / 4.0);
            let r = (d[0] * d[0].transpose()
                + d[1] * d[1].transpose()
                + d[2] * d[2].transpose()
                + sd * sd.transpose())
                * (ms / 20.0);
            let j = ldpm::math::Mat3::identity() * r.trace() - r;
            let sk = ldpm::math::skew(&s);
            let b = &mut out[node as usize];
            for a in 0..3 {
                b[(a, a)] += ms;
                for c in 0..3 {
                    b[(a, 3 + c)] -= sk[(a, c)];
                    b[(3 + a, c)] += sk[(a, c)];
                    b[(3 + a, 3 + c)] += j[(a, c)];
                }
            }
        }
    }
    out
}

/// As [`elastic_box`] with both lumped and block masses.
pub fn elastic_box_block(n: [usize; 3], h: f64, jitter: f64, seed: u64) -> Model<TestElastic> {
    let options = ModelOptions::default();
    let (pos, tets) = kuhn_box(n, h, jitter, seed);
    let facets = all_facets(&pos, &tets);
    let lumped = lumped_masses(&pos, &facets, options.density);
    let block = block_masses(&pos, &facets, options.density);
    let law = TestElastic {
        en: 30_000.0,
        et: 0.25 * 30_000.0,
    };
    Model::new(
        law,
        pos,
        tets,
        &facets,
        Masses {
            lumped,
            block: Some(block),
        },
        options,
    )
    .expect("valid test model")
}
