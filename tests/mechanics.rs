//! Integration tests of the mechanics layer against the formulation's test vectors (§9.2).

use ldpm::geometry::{Facet, FACET_EDGES};
use ldpm::math::{Vec3, Vec6};
use ldpm::mechanics::{facet_jump, facet_strain, tet_volumetric_strain, VolumetricStrain};

/// Any unit vector orthogonal to `n`, and `l = n × m`.
fn completion(n: &Vec3) -> (Vec3, Vec3) {
    let t = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let m = (t - n * n.dot(&t)).normalize();
    (m, n.cross(&m))
}

/// The irregular tetrahedron of §9.2.
fn irregular_nodes() -> [Vec3; 4] {
    [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(2.0, 1.5, 3.0),
        Vec3::new(-1.0, 0.5, 0.0),
        Vec3::new(0.5, 2.0, 1.0),
    ]
}

/// Facets of the §9.2 tet with the centroids of its table and the projected normals (edge
/// directions); the triangle vertices and areas are irrelevant to the strain and left at zero.
fn irregular_facets() -> Vec<Facet> {
    let x = irregular_nodes();
    let c = [
        [1.117562, 0.905610, 1.257039],
        [0.949189, 0.768898, 1.155379],
        [0.323515, 0.638338, 0.439689],
        [0.488670, 0.604861, 0.676807],
        [0.552088, 0.852779, 0.584533],
        [0.885616, 0.956014, 0.923313],
        [0.565547, 1.063751, 1.306001],
        [0.628734, 0.864857, 1.182543],
        [0.824521, 1.306936, 1.486544],
        [1.056081, 1.244754, 1.464746],
        [0.299152, 1.134512, 0.959826],
        [0.197183, 0.969096, 0.599249],
    ];
    (0..12)
        .map(|k| {
            let [a, b] = FACET_EDGES[k];
            let e = x[b] - x[a];
            let n = e.normalize();
            let (m, l) = completion(&n);
            Facet {
                tet: 0,
                nodes: [a as u32, b as u32],
                vertices: [Vec3::zeros(); 3],
                centroid: Vec3::new(c[k][0], c[k][1], c[k][2]),
                area: 0.0,
                projected_area: 0.0,
                triangle_normal: n,
                n,
                m,
                l,
                length: e.norm(),
                sub_volumes: [0.0, 0.0],
            }
        })
        .collect()
}

#[test]
fn irregular_tet_strain_table_9_2() {
    let x = irregular_nodes();
    let facets = irregular_facets();
    let mut q = [Vec6::zeros(); 4];
    q[1] = Vec6::new(1e-3, 2e-3, -1e-3, 5e-4, 0.0, 0.0);
    // (facet, ℓ, e_N, e_T) from §9.2.
    let table = [
        (0, 3.5, 1.155620e-4, 9.374094e-4),
        (1, 3.5, 1.050459e-4, 9.591431e-4),
        (6, 4.358899, 1.154013e-4, 7.375708e-4),
        (7, 4.358899, 1.029481e-4, 7.607243e-4),
        (8, 2.549510, -3.186813e-4, 1.185931e-3),
        (9, 2.549510, -3.290860e-4, 1.191467e-3),
    ];
    for (k, f) in facets.iter().enumerate() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let e = facet_strain(f, &x[i], &x[j], &q[i], &q[j]);
        let et = e[1].hypot(e[2]);
        match table.iter().find(|r| r.0 == k) {
            Some(&(_, len, en, etr)) => {
                assert!(
                    (f.length - len).abs() < 1e-6,
                    "facet {k} length {}",
                    f.length
                );
                assert!(
                    (e[0] - en).abs() < 2e-5 * en.abs(),
                    "facet {k} e_N {} vs {en}",
                    e[0]
                );
                assert!((et - etr).abs() < 2e-5 * etr, "facet {k} e_T {et} vs {etr}");
            }
            None => {
                assert_eq!(e, [0.0; 3], "facet {k} does not touch node 1");
            }
        }
    }
}

#[test]
fn irregular_tet_rigid_motion_has_no_jump() {
    let x = irregular_nodes();
    let t = Vec3::new(0.3, -0.2, 0.7);
    let w = Vec3::new(1e-3, -2e-3, 5e-4);
    let q: Vec<Vec6> = x
        .iter()
        .map(|xi| {
            let u = t + w.cross(xi);
            Vec6::new(u.x, u.y, u.z, w.x, w.y, w.z)
        })
        .collect();
    for f in irregular_facets() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let jump = facet_jump(&f, &x[i], &x[j], &q[i], &q[j]);
        assert!(jump.norm() < 1e-15, "jump {}", jump.norm());
    }
}

#[test]
fn irregular_tet_affine_field_gives_n_eps_n() {
    let x = irregular_nodes();
    let eps = nalgebra::Matrix3::new(1e-3, 2e-4, -3e-4, 2e-4, -5e-4, 1e-4, -3e-4, 1e-4, 7e-4);
    let q: Vec<Vec6> = x
        .iter()
        .map(|xi| {
            let u = eps * xi;
            Vec6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0)
        })
        .collect();
    for f in irregular_facets() {
        let (i, j) = (f.nodes[0] as usize, f.nodes[1] as usize);
        let e = facet_strain(&f, &x[i], &x[j], &q[i], &q[j]);
        let expect = f.n.dot(&(eps * f.n));
        assert!((e[0] - expect).abs() < 1e-15, "{} vs {expect}", e[0]);
        // The tet's e_V under the same field: tr(ε)/3 to first order (§4.3).
        let u = [eps * x[0], eps * x[1], eps * x[2], eps * x[3]];
        let lin = tet_volumetric_strain(&x, &u, VolumetricStrain::Linear);
        assert!((lin - eps.trace() / 3.0).abs() < 1e-15);
        let nl = tet_volumetric_strain(&x, &u, VolumetricStrain::Nonlinear);
        let exact = ((nalgebra::Matrix3::identity() + eps).determinant() - 1.0) / 3.0;
        assert!((nl - exact).abs() < 1e-14);
    }
}

#[path = "support/lattice.rs"]
mod lattice;
use lattice::*;
use ldpm::mechanics::{Model, Tangent};

fn random_q(n: usize, scale: f64, seed: u64) -> Vec<Vec6> {
    let mut r = Mix(seed);
    (0..n)
        .map(|_| Vec6::from_fn(|_, _| (2.0 * r.next() - 1.0) * scale))
        .collect()
}

#[test]
fn cells_partition_the_block() {
    // Sub-volumes of the zero-radius facets partition every tet (§3.5): Σ = block volume.
    let (pos, tets) = kuhn_block(3, 2.0, 0.2, 7);
    let facets = all_facets(&pos, &tets);
    let v: f64 = facets
        .iter()
        .map(|f| f.sub_volumes[0] + f.sub_volumes[1])
        .sum();
    assert!((v - 216.0).abs() < 1e-10, "{v}");
    let m = lumped_masses(&pos, &facets, 1.0);
    let total: f64 = m.iter().map(|m| m[0]).sum();
    assert!((total - 216.0).abs() < 1e-10);
}

#[test]
fn forces_equal_assembled_stiffness_times_q() {
    let mut model = elastic_block(3, 2.0, 0.2, 11);
    let q = random_q(model.n_nodes(), 1e-3, 3);
    let mut f = vec![Vec6::zeros(); model.n_nodes()];
    model.internal_forces(&q, &mut f).unwrap();
    let k = model.assemble_stiffness(Tangent::Elastic);
    let x: Vec<f64> = q.iter().flat_map(|v| v.iter().copied()).collect();
    let mut y = vec![0.0; x.len()];
    k.mul_vec(&x, &mut y).unwrap();
    let fmax = f.iter().map(|v| v.amax()).fold(0.0, f64::max);
    for (i, v) in f.iter().enumerate() {
        for c in 0..6 {
            assert!((v[c] - y[6 * i + c]).abs() < 1e-12 * fmax, "dof {i}.{c}");
        }
    }
    // Symmetric, and the elastic energy ½ qᵀKq = ½ Σ ℓA* σ·e (§5.3).
    for (r, c, v) in k.triplets() {
        assert!((v - k.get(c, r)).abs() < 1e-9 * v.abs().max(1.0));
    }
    let qkq: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
    let ee = model.elastic_energy();
    assert!((0.5 * qkq - ee).abs() < 1e-12 * ee, "{} vs {ee}", 0.5 * qkq);
}

#[cfg(feature = "parallel")]
#[test]
fn forces_bit_identical_for_1_and_2_threads() {
    let mut model = elastic_block(8, 1.0, 0.2, 5); // 3072 tets, 36 864 facets
    let q = random_q(model.n_nodes(), 1e-3, 9);
    let run = |threads: usize, model: &mut Model<TestElastic>| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut f = vec![Vec6::zeros(); model.n_nodes()];
            model.internal_forces(&q, &mut f).unwrap();
            model.commit();
            (f, model.internal_work(), model.elastic_energy())
        })
    };
    let mut m2 = model.clone();
    let (f1, w1, e1) = run(1, &mut model);
    let (f2, w2, e2) = run(2, &mut m2);
    assert!(f1.iter().zip(&f2).all(|(a, b)| a
        .iter()
        .zip(b.iter())
        .all(|(x, y)| x.to_bits() == y.to_bits())));
    assert_eq!(w1.to_bits(), w2.to_bits());
    assert_eq!(e1.to_bits(), e2.to_bits());
}

#[test]
fn commit_and_revert_of_trial_states() {
    let mut model = elastic_block(2, 1.0, 0.1, 1);
    let nn = model.n_nodes();
    let q = random_q(nn, 1e-3, 2);
    let mut f = vec![Vec6::zeros(); nn];
    model.internal_forces(&q, &mut f).unwrap();
    assert!(model.has_trial());
    model.revert();
    assert!(model.committed_states().iter().all(|s| s.s == [0.0; 3]));
    assert_eq!(model.internal_work(), 0.0);
    model.internal_forces(&q, &mut f).unwrap();
    model.commit();
    // Linear law from zero: trapezoidal work = ½ Σ ℓA* σ·e = elastic energy.
    let (w, e) = (model.internal_work(), model.elastic_energy());
    assert!(w > 0.0 && (w - e).abs() < 1e-12 * e);
    assert!(model.committed_states().iter().any(|s| s.s != [0.0; 3]));
}

#[test]
fn nan_is_reported_as_divergence_naming_the_facet() {
    let mut model = elastic_block(2, 1.0, 0.0, 1);
    let nn = model.n_nodes();
    let mut q = vec![Vec6::zeros(); nn];
    q[5][1] = f64::NAN;
    model.set_clock(42, 1e-3);
    let mut f = vec![Vec6::zeros(); nn];
    let err = model.internal_forces(&q, &mut f).unwrap_err();
    let first = (0..model.n_facets())
        .find(|&k| model.facet_nodes(k).contains(&5))
        .unwrap();
    match err {
        ldpm::Error::Diverged { step, facet, .. } => {
            assert_eq!(step, 42);
            assert_eq!(facet, Some(first));
        }
        e => panic!("unexpected {e}"),
    }
    // Wrong lengths are an error naming the input, not a panic.
    match model.internal_forces(&q[1..], &mut f) {
        Err(ldpm::Error::SizeMismatch {
            what,
            expected,
            got,
        }) => {
            assert_eq!((expected, got), (nn, nn - 1));
            assert!(what.contains('q'), "{what}");
        }
        other => panic!("expected SizeMismatch, got {other:?}"),
    }
}

#[test]
fn love_weber_stress_satisfies_virtual_work() {
    // For an affine field u = ε x, θ = 0, every jump is ℓ ε n, so
    // qᵀF_int = Σ ℓA* t·(ε n) = V tr(ε σ̄) with σ̄ = (1/V) Σ ℓA* n ⊗ t (§5.3).
    let mut model = elastic_block(3, 2.0, 0.2, 4);
    let eps = nalgebra::Matrix3::new(1e-4, 3e-5, 0.0, -2e-5, -4e-5, 1e-5, 2e-5, 0.0, 6e-5);
    let q: Vec<Vec6> = model
        .positions()
        .iter()
        .map(|x| {
            let u = eps * x;
            Vec6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0)
        })
        .collect();
    let mut f = vec![Vec6::zeros(); model.n_nodes()];
    model.internal_forces(&q, &mut f).unwrap();
    let v = 216.0;
    let s = model.macro_stress(0..model.n_facets(), v).unwrap();
    let work: f64 = q.iter().zip(&f).map(|(a, b)| a.dot(b)).sum();
    let vw = v * (eps * s).trace();
    assert!((work - vw).abs() < 1e-10 * work.abs(), "{work} vs {vw}");
    // Uniaxial-like check of magnitude: σ̄_xx is of order E0 ε_xx.
    assert!(s[(0, 0)] > 0.0);
    assert!(model.macro_stress(0..model.n_facets(), -1.0).is_err());
}

#[test]
fn support_facets_match_the_tessellation_at_zero_radius() {
    use ldpm::geometry::tessellation::tessellate_tet;
    use ldpm::geometry::FacetNormal;
    let (pos, tets) = kuhn_block(2, 3.0, 0.25, 8);
    for (t, tet) in tets.iter().enumerate() {
        let x = tet.map(|v| pos[v as usize]);
        let ours = zero_radius_facets(&x, t as u32, *tet);
        let theirs = tessellate_tet(&x, &[0.0; 4], t as u32, *tet, FacetNormal::Projected);
        for (a, b) in ours.iter().zip(theirs.iter()) {
            assert_eq!(a.nodes, b.nodes);
            assert!((a.centroid - b.centroid).norm() < 1e-12);
            assert!((a.projected_area - b.projected_area).abs() < 1e-12);
            assert!((a.n - b.n).norm() < 1e-12);
            assert!((a.sub_volumes[0] - b.sub_volumes[0]).abs() < 1e-12);
            assert!((a.sub_volumes[1] - b.sub_volumes[1]).abs() < 1e-12);
        }
    }
}

#[test]
fn model_on_tessellated_irregular_tet_reproduces_9_2() {
    // The §9.2 tet through the real tessellation (radii d/2) and the Model.
    use ldpm::geometry::tessellation::tessellate_tet;
    use ldpm::geometry::FacetNormal;
    use ldpm::law::Elastic;
    use ldpm::mechanics::{Masses, ModelOptions};
    let x = irregular_nodes();
    let r = [0.3, 0.45, 0.5, 0.6];
    let facets = tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Projected);
    let masses = Masses {
        lumped: lumped_masses(&x, &facets, 2.4e-9),
        block: None,
    };
    let law = Elastic::new(30_000.0, 0.25).unwrap();
    let mut model = Model::new(
        law,
        x.to_vec(),
        vec![[0, 1, 2, 3]],
        &facets,
        masses,
        ModelOptions::default(),
    )
    .unwrap();
    let mut q = vec![Vec6::zeros(); 4];
    q[1] = Vec6::new(1e-3, 2e-3, -1e-3, 5e-4, 0.0, 0.0);
    let mut f = vec![Vec6::zeros(); 4];
    model.internal_forces(&q, &mut f).unwrap();
    let table = [
        (0, 1.155620e-4, 9.374094e-4),
        (1, 1.050459e-4, 9.591431e-4),
        (6, 1.154013e-4, 7.375708e-4),
        (7, 1.029481e-4, 7.607243e-4),
        (8, -3.186813e-4, 1.185931e-3),
        (9, -3.290860e-4, 1.191467e-3),
    ];
    for (k, en, et) in table {
        let e = model.strains()[k];
        assert!(
            (e[0] - en).abs() < 1e-5 * en.abs(),
            "facet {k}: {} vs {en}",
            e[0]
        );
        assert!((e[1].hypot(e[2]) - et).abs() < 1e-5 * et, "facet {k}");
    }
    // A* of §9.2 (6 digits) and the tet volume.
    let a_star = [
        0.078961, 0.067104, 0.156677, 0.121385, 0.148939, 0.150923, 0.063548, 0.058480, 0.154299,
        0.146512, 0.171965, 0.171131,
    ];
    for (k, a) in a_star.iter().enumerate() {
        assert!((model.facet_info(k).area - a).abs() < 2e-6, "A*[{k}]");
    }
    assert!((model.tet_volumes()[0].abs() - 1.291667).abs() < 1e-6);
    // Forces on the 4 nodes balance.
    let sf: nalgebra::Vector3<f64> = f.iter().map(|v| Vec3::new(v[0], v[1], v[2])).sum();
    assert!(sf.norm() < 1e-12);
}

#[test]
fn facet_energies_match_separate_sums() {
    let mut model = elastic_block(3, 2.0, 0.2, 12);
    let q = random_q(model.n_nodes(), 1e-3, 13);
    let mut f = vec![Vec6::zeros(); model.n_nodes()];
    model.internal_forces(&q, &mut f).unwrap();
    let (e, d) = model.facet_energies();
    assert_eq!(e.to_bits(), model.elastic_energy().to_bits());
    assert_eq!(d.to_bits(), model.dissipated_energy().to_bits());
}

#[test]
fn model_volumetric_strain_modes_match_kinematics() {
    use ldpm::mechanics::{ModelOptions, VolumetricStrain};
    for mode in [VolumetricStrain::Nonlinear, VolumetricStrain::Linear] {
        let opts = ModelOptions {
            volumetric: mode,
            ..Default::default()
        };
        let mut model = elastic_block_with(2, 2.0, 0.2, 3, opts);
        let q = random_q(model.n_nodes(), 1e-2, 4);
        let mut f = vec![Vec6::zeros(); model.n_nodes()];
        model.internal_forces(&q, &mut f).unwrap();
        for (t, tet) in model.tets().iter().enumerate() {
            let x = tet.map(|v| model.positions()[v as usize]);
            let u = tet.map(|v| {
                let w = q[v as usize];
                Vec3::new(w[0], w[1], w[2])
            });
            let ev = tet_volumetric_strain(&x, &u, mode);
            let got = model.tet_volumetric_strains()[t];
            assert!((got - ev).abs() < 1e-14, "{mode:?} tet {t}: {got} vs {ev}");
        }
    }
}

#[test]
fn actual_normal_option_uses_true_triangle() {
    use ldpm::geometry::tessellation::tessellate_tet;
    use ldpm::geometry::FacetNormal;
    use ldpm::law::Elastic;
    use ldpm::mechanics::{Masses, ModelOptions};
    let x = irregular_nodes();
    let r = [0.3, 0.45, 0.5, 0.6];
    let facets = tessellate_tet(&x, &r, 0, [0, 1, 2, 3], FacetNormal::Actual);
    let opts = ModelOptions {
        normal: FacetNormal::Actual,
        ..Default::default()
    };
    let masses = Masses {
        lumped: lumped_masses(&x, &facets, 2.4e-9),
        block: None,
    };
    let law = Elastic::new(30_000.0, 0.25).unwrap();
    let mut model = Model::new(law, x.to_vec(), vec![[0, 1, 2, 3]], &facets, masses, opts).unwrap();
    // True areas of §9.2 and n along the triangle normal, pointing from I to J.
    let a_true = [
        0.134146, 0.114525, 0.206559, 0.157255, 0.178068, 0.180876, 0.073158, 0.067339, 0.259134,
        0.258550, 0.294753, 0.296469,
    ];
    for (k, a) in a_true.iter().enumerate() {
        assert!((model.facet_info(k).area - a).abs() < 2e-6);
        let [n, m, l] = model.facet_frame(k);
        assert!((n - facets[k].triangle_normal).norm() < 1e-12);
        assert!(n.dot(&m).abs() < 1e-12 && (n.cross(&m) - l).norm() < 1e-12);
        let [i, j] = model.facet_nodes(k);
        assert!(n.dot(&(x[j as usize] - x[i as usize])) > 0.0);
    }
    // Rigid motion still gives no strain; forces of any state still balance.
    let w = Vec3::new(1e-3, 2e-3, -5e-4);
    let q: Vec<Vec6> = x
        .iter()
        .map(|p| {
            let u = w.cross(p);
            Vec6::new(u.x, u.y, u.z, w.x, w.y, w.z)
        })
        .collect();
    let mut f = vec![Vec6::zeros(); 4];
    model.internal_forces(&q, &mut f).unwrap();
    assert!(model
        .strains()
        .iter()
        .all(|e| e.iter().all(|v| v.abs() < 1e-15)));
    let q = random_q(4, 1e-3, 5);
    model.internal_forces(&q, &mut f).unwrap();
    let (mut sf, mut sm) = (Vec3::zeros(), Vec3::zeros());
    for (p, v) in x.iter().zip(&f) {
        let ff = Vec3::new(v[0], v[1], v[2]);
        sf += ff;
        sm += Vec3::new(v[3], v[4], v[5]) + p.cross(&ff);
    }
    let scale = f.iter().map(|v| v.amax()).fold(0.0, f64::max);
    assert!(sf.norm() < 1e-12 * scale && sm.norm() < 1e-12 * scale);
}

#[test]
fn invalid_models_are_rejected_with_names() {
    use ldpm::mechanics::{Masses, ModelOptions};
    let x = irregular_nodes();
    let good = irregular_facets();
    let masses = || Masses {
        lumped: vec![Vec6::repeat(1e-9); 4],
        block: None,
    };
    let build = |facets: &[Facet], tets: Vec<[u32; 4]>, m: Masses| {
        Model::new(
            TestElastic { en: 1.0, et: 1.0 },
            x.to_vec(),
            tets,
            facets,
            m,
            ModelOptions::default(),
        )
    };
    assert!(build(&good, vec![[0, 1, 2, 3]], masses()).is_ok());
    // A frame rounded to 6 digits is accepted (and re-orthonormalised).
    let mut rounded = good.clone();
    for f in &mut rounded {
        f.m = f.m.map(|v| (v * 1e6).round() / 1e6);
        f.n = f.n.map(|v| (v * 1e6).round() / 1e6);
    }
    assert!(build(&rounded, vec![[0, 1, 2, 3]], masses()).is_ok());
    let mut bad = good.clone();
    bad[3].m = bad[3].n;
    let e = build(&bad, vec![[0, 1, 2, 3]], masses()).unwrap_err();
    assert!(e.to_string().contains("facet 3"), "{e}");
    let mut bad = good.clone();
    bad[5].tet = 2;
    assert!(build(&bad, vec![[0, 1, 2, 3]], masses()).is_err());
    let mut bad = good.clone();
    bad[0].nodes = [1, 1];
    assert!(build(&bad, vec![[0, 1, 2, 3]], masses()).is_err());
    // Flat tet, wrong mass count, non-positive mass.
    assert!(build(&good, vec![[0, 1, 2, 2]], masses()).is_err());
    let m3 = Masses {
        lumped: vec![Vec6::repeat(1e-9); 3],
        block: None,
    };
    assert!(build(&good, vec![[0, 1, 2, 3]], m3).is_err());
    let mut m0 = masses();
    m0.lumped[2][4] = 0.0;
    let e = build(&good, vec![[0, 1, 2, 3]], m0).unwrap_err();
    assert!(e.to_string().contains("masses.lumped[2]"), "{e}");
}

/// A nonlinear, coupled test law with an analytic tangent:
/// σ_N = E e_N + k e_M e_L + c e_N³, σ_M = G e_M + k e_N e_L, σ_L = G e_L + k e_N e_M.
#[derive(Clone, Copy, Debug)]
struct Coupled {
    e: f64,
    g: f64,
    k: f64,
    c: f64,
}

impl ldpm::law::FacetLaw for Coupled {
    type State = TestElasticState;
    fn update(
        &self,
        _: &ldpm::law::FacetInfo,
        _: &Self::State,
        s: &ldpm::law::FacetStrain,
    ) -> Self::State {
        let [n, m, l] = s.e;
        TestElasticState {
            e: s.e,
            s: [
                self.e * n + self.k * m * l + self.c * n * n * n,
                self.g * m + self.k * n * l,
                self.g * l + self.k * n * m,
            ],
        }
    }
    fn traction(st: &Self::State) -> Vec3 {
        Vec3::new(st.s[0], st.s[1], st.s[2])
    }
    fn tangent(&self, _: &ldpm::law::FacetInfo, st: &Self::State) -> ldpm::math::Mat3 {
        let [n, m, l] = st.e;
        let (k, e, g) = (self.k, self.e, self.g);
        ldpm::math::Mat3::new(
            e + 3.0 * self.c * n * n,
            k * l,
            k * m,
            k * l,
            g,
            k * n,
            k * m,
            k * n,
            g,
        )
    }
    fn elastic_moduli(&self) -> (f64, f64) {
        (self.e, self.g)
    }
}

#[test]
fn current_tangent_stiffness_is_derivative_of_forces() {
    use ldpm::mechanics::ModelOptions;
    let law = Coupled {
        e: 30_000.0,
        g: 7_500.0,
        k: 2e6,
        c: 1e10,
    };
    let mut model = box_model(law, [2, 2, 2], 3.0, 0.2, 21, ModelOptions::default());
    let nn = model.n_nodes();
    let q = random_q(nn, 3e-3, 22);
    let mut f = vec![Vec6::zeros(); nn];
    model.internal_forces(&q, &mut f).unwrap();
    let k = model.assemble_stiffness(Tangent::Current);
    model.revert();
    let h = 1e-7;
    for dof in [0, 7, 20, 45, 83, 130, 161] {
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[dof / 6][dof % 6] += h;
        qm[dof / 6][dof % 6] -= h;
        let (mut fp, mut fm) = (f.clone(), f.clone());
        model.internal_forces(&qp, &mut fp).unwrap();
        model.internal_forces(&qm, &mut fm).unwrap();
        model.revert();
        let col_max = (0..6 * nn).map(|r| k.get(r, dof).abs()).fold(0.0, f64::max);
        for r in 0..6 * nn {
            let fd = (fp[r / 6][r % 6] - fm[r / 6][r % 6]) / (2.0 * h);
            assert!(
                (fd - k.get(r, dof)).abs() < 1e-5 * col_max,
                "dof {dof} row {r}: {fd} vs {}",
                k.get(r, dof)
            );
        }
    }
    // The coupled tangent differs from the elastic one (the test is not trivial).
    let ke = model.assemble_stiffness(Tangent::Elastic);
    let diff = k
        .values
        .iter()
        .zip(&ke.values)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 1e-3 * ke.values.iter().map(|v| v.abs()).fold(0.0, f64::max));
}

#[test]
fn fused_update_and_commit_equals_internal_forces_then_commit() {
    // A law with history (tensile damage, compression), a block large enough for several
    // chunks of the facet loop, and strains that grow, reverse and grow again: every step's
    // forces, states, strains and accumulated work of `internal_forces_committed` must be the
    // bits of `internal_forces` + `commit`.
    use ldpm::law::{Ldpm2011, Ldpm2011Params};
    use ldpm::mechanics::ModelOptions;
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let mut a = box_model(law, [6, 6, 6], 5.0, 0.2, 31, ModelOptions::default());
    assert!(a.n_facets() > 2 * 2048, "{} facets", a.n_facets());
    let mut b = a.clone();
    let nn = a.n_nodes();
    let dir = random_q(nn, 1e-3, 32);
    let (mut fa, mut fb) = (vec![Vec6::zeros(); nn], vec![Vec6::zeros(); nn]);
    for (step, s) in [0.2, 0.6, 1.0, 0.4, -0.5, 1.5, 2.5].into_iter().enumerate() {
        let q: Vec<Vec6> = dir.iter().map(|d| d * s).collect();
        a.internal_forces(&q, &mut fa).unwrap();
        a.commit();
        b.internal_forces_committed(&q, &mut fb).unwrap();
        assert!(!b.has_trial());
        let bits = |v: &[Vec6]| -> Vec<u64> {
            v.iter()
                .flat_map(|x| x.iter().map(|y| y.to_bits()).collect::<Vec<_>>())
                .collect()
        };
        assert_eq!(bits(&fa), bits(&fb), "forces of step {step}");
        assert_eq!(
            a.committed_states(),
            b.committed_states(),
            "states of step {step}"
        );
        assert_eq!(
            a.committed_strains(),
            b.committed_strains(),
            "strains of step {step}"
        );
        assert_eq!(
            a.internal_work().to_bits(),
            b.internal_work().to_bits(),
            "work of step {step}"
        );
    }
    // The loading reached the softening branch, so the history was exercised.
    assert!(b.committed_states().iter().any(|s| s.damage > 0.0));
}

#[test]
fn any_facet_order_gives_the_same_strains_and_forces() {
    // The internal-force loop groups consecutive facets of one tet; facets in any other order
    // (here shuffled, so most groups hold one facet) must give the same strains bit for bit
    // and the same node forces to rounding (the per-node sums run in another order).
    use ldpm::mechanics::{Masses, ModelOptions};
    let (pos, tets) = kuhn_block(3, 2.0, 0.2, 13);
    let facets = all_facets(&pos, &tets);
    let mut perm: Vec<usize> = (0..facets.len()).collect();
    let mut r = Mix(21);
    for i in (1..perm.len()).rev() {
        let j = ((r.next() * (i + 1) as f64) as usize).min(i);
        perm.swap(i, j);
    }
    let shuffled: Vec<Facet> = perm.iter().map(|&k| facets[k]).collect();
    let mut a = elastic_model(pos.clone(), tets.clone(), ModelOptions::default());
    let law = TestElastic {
        en: 30_000.0,
        et: 0.25 * 30_000.0,
    };
    let masses = Masses {
        lumped: lumped_masses(&pos, &facets, ModelOptions::default().density),
        block: None,
    };
    let mut b = Model::new(law, pos, tets, &shuffled, masses, ModelOptions::default()).unwrap();
    let q = random_q(a.n_nodes(), 1e-3, 17);
    let mut fa = vec![Vec6::zeros(); a.n_nodes()];
    let mut fb = fa.clone();
    a.internal_forces(&q, &mut fa).unwrap();
    b.internal_forces(&q, &mut fb).unwrap();
    for (kb, &ka) in perm.iter().enumerate() {
        assert_eq!(
            a.strains()[ka].map(f64::to_bits),
            b.strains()[kb].map(f64::to_bits),
            "facet {ka}"
        );
    }
    let fmax = fa.iter().map(|v| v.amax()).fold(0.0, f64::max);
    assert!(fmax > 0.0);
    for (i, (x, y)) in fa.iter().zip(&fb).enumerate() {
        assert!((x - y).amax() < 1e-13 * fmax, "node {i}: {x} vs {y}");
    }
    assert!((a.elastic_energy() - b.elastic_energy()).abs() < 1e-13 * a.elastic_energy());
    // With the LDPM law, whose states record e_V: every facet gets its own tet's volumetric
    // strain whatever the order.
    use ldpm::law::{Ldpm2011, Ldpm2011Params};
    let law = Ldpm2011::new(Ldpm2011Params::benchmark_2026()).unwrap();
    let (pos, tets) = kuhn_block(3, 2.0, 0.2, 13);
    let masses = Masses {
        lumped: lumped_masses(&pos, &facets, ModelOptions::default().density),
        block: None,
    };
    let build = |f: &[Facet]| {
        Model::new(
            law.clone(),
            pos.clone(),
            tets.clone(),
            f,
            masses.clone(),
            ModelOptions::default(),
        )
        .unwrap()
    };
    let (mut la, mut lb) = (build(&facets), build(&shuffled));
    la.internal_forces_committed(&q, &mut fa).unwrap();
    lb.internal_forces_committed(&q, &mut fb).unwrap();
    for (kb, &ka) in perm.iter().enumerate() {
        let (sa, sb) = (&la.committed_states()[ka], &lb.committed_states()[kb]);
        assert_eq!(sa.e_v.to_bits(), sb.e_v.to_bits(), "e_V of facet {ka}");
        assert_eq!(sa.e.map(f64::to_bits), sb.e.map(f64::to_bits), "facet {ka}");
    }
}
