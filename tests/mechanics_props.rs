//! Property tests of the mechanics layer (formulation §4.2, §5.1).

#[path = "support/lattice.rs"]
mod lattice;
use lattice::*;
use ldpm::math::{Vec3, Vec6};
use ldpm::mechanics::{Model, Tangent};
use proptest::prelude::*;

fn forces(model: &mut Model<TestElastic>, q: &[Vec6]) -> Vec<Vec6> {
    let mut f = vec![Vec6::zeros(); model.n_nodes()];
    model.internal_forces(q, &mut f).unwrap();
    model.revert();
    f
}

fn random_q(n: usize, scale: f64, seed: u64) -> Vec<Vec6> {
    let mut r = Mix(seed);
    (0..n)
        .map(|_| Vec6::from_fn(|_, _| (2.0 * r.next() - 1.0) * scale))
        .collect()
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(a, b, c)| Vec3::new(a, b, c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Rigid-body motion u_I = t + w × x_I, θ_I = w gives zero strains and forces (§4.2).
    #[test]
    fn rigid_motion_gives_zero_strain_and_force(seed in 0u64..1000, t in vec3(), w in vec3(),
                                                jitter in 0.0..0.3f64) {
        let mut model = elastic_block(2, 3.0, jitter, seed);
        let (t, w) = (t * 0.1, w * 1e-3);
        let q: Vec<Vec6> = model.positions().iter().map(|x| {
            let u = t + w.cross(x);
            Vec6::new(u.x, u.y, u.z, w.x, w.y, w.z)
        }).collect();
        let f = forces(&mut model, &q);
        // Scale: a strain of 1e-3 gives forces of order E0·h²·1e-3 ≈ 270 N.
        for v in &f { prop_assert!(v.amax() < 1e-8, "{}", v.amax()); }
        let mut f2 = vec![Vec6::zeros(); model.n_nodes()];
        model.internal_forces(&q, &mut f2).unwrap();
        for e in model.strains().iter() { prop_assert!(e.iter().all(|v| v.abs() < 1e-15)); }
    }

    /// Forces and moments of any state sum to zero: Σ f = 0 and Σ (m + x × f) = 0 (§5.1).
    #[test]
    fn forces_and_moments_balance(seed in 0u64..1000, jitter in 0.0..0.3f64) {
        let mut model = elastic_block(2, 3.0, jitter, seed);
        let q = random_q(model.n_nodes(), 1e-3, seed + 1);
        let f = forces(&mut model, &q);
        let mut sf = Vec3::zeros();
        let mut sm = Vec3::zeros();
        let mut scale: f64 = 0.0;
        for (x, v) in model.positions().iter().zip(&f) {
            let ff = Vec3::new(v[0], v[1], v[2]);
            let mm = Vec3::new(v[3], v[4], v[5]);
            sf += ff;
            sm += mm + x.cross(&ff);
            scale = scale.max(ff.norm() * 6.0).max(mm.norm());
        }
        prop_assert!(sf.norm() < 1e-12 * scale, "Σf {}", sf.norm());
        prop_assert!(sm.norm() < 1e-12 * scale, "Σm {}", sm.norm());
    }

    /// Affine field u = ε x, θ = 0: e_N = n·ε·n and e_M = m·ε·n on projected facets (§4.2).
    #[test]
    fn affine_field_gives_projected_strain(seed in 0u64..1000, jitter in 0.0..0.3f64,
                                           a in vec3(), b in vec3(), c in vec3()) {
        let mut model = elastic_block(2, 3.0, jitter, seed);
        let eps = nalgebra::Matrix3::from_columns(&[a, b, c]) * 1e-3;
        let q: Vec<Vec6> = model.positions().iter().map(|x| {
            let u = eps * x;
            Vec6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0)
        }).collect();
        let mut f = vec![Vec6::zeros(); model.n_nodes()];
        model.internal_forces(&q, &mut f).unwrap();
        for k in 0..model.n_facets() {
            let [n, m, l] = model.facet_frame(k);
            let e = model.strains()[k];
            prop_assert!((e[0] - n.dot(&(eps * n))).abs() < 1e-15);
            prop_assert!((e[1] - m.dot(&(eps * n))).abs() < 1e-15);
            prop_assert!((e[2] - l.dot(&(eps * n))).abs() < 1e-15);
        }
    }

    /// The elastic 12×12 facet stiffness, assembled, equals the central finite-difference
    /// derivative of the internal forces.
    #[test]
    fn stiffness_is_derivative_of_forces(seed in 0u64..1000, jitter in 0.0..0.3f64,
                                         dof in 0usize..(27 * 6)) {
        let mut model = elastic_block(2, 3.0, jitter, seed);
        let nn = model.n_nodes();
        let q = random_q(nn, 1e-3, seed + 7);
        let h = 1e-6;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[dof / 6][dof % 6] += h;
        qm[dof / 6][dof % 6] -= h;
        let fp = forces(&mut model, &qp);
        let fm = forces(&mut model, &qm);
        let k = model.assemble_stiffness(Tangent::Elastic);
        let mut col_max: f64 = 0.0;
        for r in 0..6 * nn { col_max = col_max.max(k.get(r, dof).abs()); }
        for r in 0..6 * nn {
            let fd = (fp[r / 6][r % 6] - fm[r / 6][r % 6]) / (2.0 * h);
            prop_assert!((fd - k.get(r, dof)).abs() < 1e-6 * col_max,
                         "row {r}: fd {fd} vs K {}", k.get(r, dof));
        }
        // Also per facet: K_f = ℓA* Bᵀ D B is symmetric positive semi-definite.
        let kf = model.facet_stiffness(0, Tangent::Elastic);
        prop_assert!((kf - kf.transpose()).amax() < 1e-9 * kf.amax());
        let ev = kf.symmetric_eigenvalues();
        prop_assert!(ev.iter().all(|&v| v > -1e-9 * kf.amax()));
    }
}
