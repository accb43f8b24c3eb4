//! Invariants of the facet laws (proptest) and the parameter layer.

use ldpm::law::{
    Elastic, FacetInfo, FacetLaw, FacetStrain, LawVariants, Ldpm2011, Ldpm2011Params, Ldpm2011State,
};
use proptest::prelude::*;

fn info(ell: f64) -> FacetInfo {
    FacetInfo {
        length: ell,
        area: 1.0,
    }
}

fn law() -> Ldpm2011 {
    Ldpm2011::new(Ldpm2011Params::cusatis2011_sec3()).unwrap()
}

/// A strain step: components up to a few ε0 in tension and into compression hardening.
fn strain() -> impl Strategy<Value = ([f64; 3], f64)> {
    (-6e-3..8e-4f64, -2e-3..2e-3f64, -2e-3..2e-3f64, 0.2..1.2f64)
        .prop_map(|(n, m, l, r)| ([n, m, l], n * r))
}

fn run(law: &Ldpm2011, ell: f64, path: &[([f64; 3], f64)]) -> Vec<Ldpm2011State> {
    let mut st = Ldpm2011State::default();
    path.iter()
        .map(|&(e, e_v)| {
            st = law.update(&info(ell), &st, &FacetStrain { e, e_v });
            st
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// In tension every state lies inside the parabola σ_N/σ_t + (σ_T/σ_s)² ≤ 1 (§6.2), for
    /// any k_t, shear softening r_s and exponent n_t.
    #[test]
    fn tension_states_inside_envelope(
        path in prop::collection::vec(strain(), 1..30),
        ell in 1.0..100.0f64,
        k_t in 0.0..1.0f64,
        r_s in 0.0..0.5f64,
        n_t in 0.0..1.0f64,
    ) {
        let law = Ldpm2011::new(Ldpm2011Params {
            k_t,
            r_s,
            n_t,
            ..Ldpm2011Params::cusatis2011_sec3()
        })
        .unwrap();
        let p = *law.params();
        for st in run(&law, ell, &path) {
            if st.e[0] > 0.0 {
                let st_mag = st.sigma[1].hypot(st.sigma[2]);
                let env = st.sigma[0] / p.sigma_t + (st_mag / p.sigma_s()).powi(2);
                prop_assert!(env <= 1.0 + 1e-9, "envelope {} at {:?}", env, st);
                prop_assert!(st.sigma[0] >= 0.0);
            }
        }
    }

    /// Rotating (e_M, e_L) by θ at every step rotates (σ_M, σ_L) by θ; σ_N is unchanged.
    #[test]
    fn isotropic_in_the_facet_plane(
        path in prop::collection::vec(strain(), 1..20),
        theta in 0.0..std::f64::consts::TAU,
    ) {
        let law = law();
        let (c, s) = (theta.cos(), theta.sin());
        let rotated: Vec<_> = path
            .iter()
            .map(|&(e, ev)| ([e[0], c * e[1] - s * e[2], s * e[1] + c * e[2]], ev))
            .collect();
        let a = run(&law, 10.0, &path);
        let b = run(&law, 10.0, &rotated);
        for (x, y) in a.iter().zip(&b) {
            let scale = 1.0 + x.sigma.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let tol = 1e-9 * scale;
            prop_assert!((x.sigma[0] - y.sigma[0]).abs() <= tol);
            prop_assert!((c * x.sigma[1] - s * x.sigma[2] - y.sigma[1]).abs() <= tol);
            prop_assert!((s * x.sigma[1] + c * x.sigma[2] - y.sigma[2]).abs() <= tol);
            prop_assert!((x.dissipated - y.dissipated).abs() <= 1e-9 * (1.0 + x.dissipated.abs()));
        }
    }

    /// The update is a pure function: the same input gives the same bits.
    #[test]
    fn update_is_pure(path in prop::collection::vec(strain(), 1..20), next in strain()) {
        let law = law();
        let st = *run(&law, 10.0, &path).last().unwrap();
        let s = FacetStrain { e: next.0, e_v: next.1 };
        let a = law.update(&info(10.0), &st, &s);
        let b = law.update(&info(10.0), &st, &s);
        prop_assert_eq!(serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
    }

    /// §6.5 rule 1: a step from tension into compression gives the same state as two steps
    /// through the crossing point e_N = 0.
    #[test]
    fn crossing_step_equals_two_steps(
        path in prop::collection::vec(strain(), 0..10),
        t in (1e-6..5e-4f64, -1e-3..1e-3f64, -1e-3..1e-3f64),
        c in strain(),
    ) {
        prop_assume!(c.0[0] < 0.0);
        let law = law();
        let mut full = path.clone();
        full.push(([t.0, t.1, t.2], 0.0));
        let st = *run(&law, 10.0, &full).last().unwrap();
        let one = law.update(&info(10.0), &st, &FacetStrain { e: c.0, e_v: c.1 });
        let lam = t.0 / (t.0 - c.0[0]);
        let mid = [0.0, t.1 + lam * (c.0[1] - t.1), t.2 + lam * (c.0[2] - t.2)];
        let s1 = law.update(&info(10.0), &st, &FacetStrain { e: mid, e_v: 0.0 });
        let two = law.update(&info(10.0), &s1, &FacetStrain { e: c.0, e_v: c.1 });
        for i in 0..3 {
            prop_assert!((one.sigma[i] - two.sigma[i]).abs() <= 1e-12 * (1.0 + one.sigma[i].abs()));
        }
        prop_assert!((one.dissipated - two.dissipated).abs() <= 1e-12);
    }

    /// Monotonic proportional tension is step-size independent (coarse vs fine steps).
    #[test]
    fn proportional_tension_is_step_independent(
        dir in (0.05..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
        to in 1e-5..1e-3f64,
        coarse in 1usize..5,
    ) {
        let law = law();
        let d = [dir.0, dir.1, dir.2];
        let mk = |n: usize| -> Vec<([f64; 3], f64)> {
            (1..=n).map(|k| {
                let f = to * k as f64 / n as f64;
                ([d[0] * f, d[1] * f, d[2] * f], 0.0)
            }).collect()
        };
        let a = *run(&law, 10.0, &mk(coarse)).last().unwrap();
        let b = *run(&law, 10.0, &mk(400)).last().unwrap();
        for i in 0..3 {
            prop_assert!((a.sigma[i] - b.sigma[i]).abs() <= 1e-9 * (1.0 + b.sigma[i].abs()));
        }
    }
}

#[test]
fn residual_shear_after_slip_at_zero_strain() {
    // §6.5 rule 2: after slip, one step back to zero total strain keeps a residual shear stress:
    // σ_N = 0, σ_M trial = σ_bs(−E0·1e-3) − αE0·3e-3 < −σ_s, so σ_M = −σ_s.
    let law = law();
    let p = *law.params();
    let mut path = vec![([-1e-3, 0.0, 0.0], -1e-3)];
    for k in 1..=3000 {
        path.push(([-1e-3, k as f64 * 1e-6, 0.0], -1e-3));
    }
    path.push(([0.0, 0.0, 0.0], 0.0));
    let s = run(&law, 10.0, &path);
    let last = s.last().unwrap();
    assert_eq!(last.sigma[0], 0.0);
    assert!(
        (last.sigma[1] + p.sigma_s()).abs() < 1e-12,
        "{:?}",
        last.sigma
    );
    // With the shortcut (rule 2 off) the stress is wiped out.
    let v = LawVariants {
        no_zero_strain_shortcut: false,
        ..LawVariants::default()
    };
    let legacy = Ldpm2011::with_variants(p, v).unwrap();
    let s = run(&legacy, 10.0, &path);
    assert_eq!(s.last().unwrap().sigma, [0.0; 3]);
}

#[test]
fn split_rule_removes_crossing_error() {
    // Tension at e_N = 5e-5 (σ_N = E0·5e-5), then one step to e_N = −5e-5 (e_V = e_N): the split
    // update gives the elastic −E0·5e-5; the literal update σ_old + E0 Δe_N = −E0·5e-5 as well,
    // but a reversal from the softening branch differs: load to 2e-4 then step to −1e-4.
    let p = Ldpm2011Params::cusatis2011_sec3();
    let split = Ldpm2011::new(p).unwrap();
    let literal = Ldpm2011::with_variants(
        p,
        LawVariants {
            split_at_crossing: false,
            ..LawVariants::default()
        },
    )
    .unwrap();
    let path = [([2e-4, 0.0, 0.0], 0.0), ([-1e-4, 0.0, 0.0], -1e-4)];
    let a = run(&split, 10.0, &path)[1];
    let b = run(&literal, 10.0, &path)[1];
    // split: compression counts from e_N = 0, σ_N = 0 (closed form −E0·1e-4).
    assert!((a.sigma[0] + p.e0 * 1e-4).abs() < 1e-9);
    // literal: σ_N,old + E0 (−3e-4), with σ_N,old = σ_bt(2e-4) = 3.25710 (§9.3).
    assert!((b.sigma[0] - (3.25710 - p.e0 * 3e-4)).abs() < 1e-4);
}

#[test]
fn elastic_only_flag_and_elastic_law() {
    let p = Ldpm2011Params {
        elastic_only: true,
        ..Ldpm2011Params::cusatis2011_sec3()
    };
    let l = Ldpm2011::new(p).unwrap();
    let el = Elastic::new(p.e0, p.alpha).unwrap();
    for e in [[1e-2, -3e-3, 2e-3], [-5e-2, 1e-3, 0.0]] {
        let s = FacetStrain { e, e_v: e[0] };
        let a = l.update(&info(10.0), &Ldpm2011State::default(), &s);
        let b = el.update(&info(10.0), &Default::default(), &s);
        assert_eq!(Ldpm2011::traction(&a), Elastic::traction(&b));
        assert_eq!(a.dissipated, 0.0);
    }
}

#[test]
fn validation_errors_name_the_field() {
    let base = Ldpm2011Params::cusatis2011_sec3();
    for name in Ldpm2011Params::NAMES {
        let mut p = base;
        let err = p.set(name, f64::NAN).unwrap_err().to_string();
        assert!(err.contains(name), "{name}: {err}");
        // and a negative value for every parameter that must be positive or non-negative
        let mut p = base;
        let err = p.set(name, -2.5).unwrap_err().to_string();
        assert!(err.contains(name) && err.contains("-2.5"), "{name}: {err}");
    }
    // constructor too
    let p = Ldpm2011Params { l_t: 0.0, ..base };
    let err = Ldpm2011::new(p).unwrap_err().to_string();
    assert!(err.contains("l_t") && err.contains('0'), "{err}");
    let p = Ldpm2011Params { k_t: 1.5, ..base };
    assert!(Ldpm2011::new(p).unwrap_err().to_string().contains("k_t"));
}

#[test]
fn jax_import_matches_presets() {
    let st = std::fs::read_to_string("tests/data/params/single_tet.jax.json").unwrap();
    assert_eq!(
        Ldpm2011Params::from_jax_json(&st).unwrap(),
        Ldpm2011Params::single_tet()
    );
    assert_eq!(
        Ldpm2011Params::from_json_any(&st).unwrap(),
        Ldpm2011Params::single_tet()
    );
    let b = std::fs::read_to_string("tests/data/params/benchmark2026.jax.json").unwrap();
    assert_eq!(
        Ldpm2011Params::from_json_any(&b).unwrap(),
        Ldpm2011Params::benchmark_2026()
    );
    // our own format round trip
    let ours = serde_json::to_string_pretty(&Ldpm2011Params::benchmark_2026()).unwrap();
    assert_eq!(
        Ldpm2011Params::from_json_any(&ours).unwrap(),
        Ldpm2011Params::benchmark_2026()
    );
    // errors name the key
    let bad = st.replace("\"ft\"", "\"fT\"");
    let e = Ldpm2011Params::from_jax_json(&bad).unwrap_err().to_string();
    assert!(e.contains("fT"), "{e}");
    let bad = st.replace("\"ft\": 3.0", "\"ft\": -3.0");
    let e = Ldpm2011Params::from_jax_json(&bad).unwrap_err().to_string();
    assert!(e.contains("sigma_t") && e.contains("-3"), "{e}");
    let bad = st.replace("\"unks\": 0", "\"unks\": 0.5");
    assert!(Ldpm2011Params::from_jax_json(&bad)
        .unwrap_err()
        .to_string()
        .contains("unks"));
    assert!(Ldpm2011Params::from_json_any("not json").is_err());
}

#[test]
fn fields_and_crack_opening() {
    // Pure tension to e_N = 4e-4 (ℓ = 10): w = ℓ (e − σ/E0), damage = 1 − σ/σ_t.
    let law = law();
    let p = *law.params();
    let path: Vec<_> = (1..=400)
        .map(|k| ([k as f64 * 1e-6, 0.0, 0.0], 0.0))
        .collect();
    let st = *run(&law, 10.0, &path).last().unwrap();
    let names = Ldpm2011::fields();
    assert_eq!(names, &["crack_opening", "damage", "dissipated_energy"]);
    let mut v = [0.0; 3];
    let info = FacetInfo {
        length: 10.0,
        area: 1.0,
    };
    law.field_values(&info, &st, &mut v);
    assert!((v[0] - 10.0 * (4e-4 - st.sigma[0] / p.e0)).abs() < 1e-15);
    assert!((v[1] - (1.0 - st.sigma[0] / p.sigma_t)).abs() < 1e-12);
    assert!(v[2] > 0.0 && v[2] < p.g_t());
}

#[test]
fn state_serde_round_trip() {
    // checkpoint / restart through JSON. serde_json (without its `float_roundtrip` feature) may
    // change the last bit of a float, so the check is to 1e-15 relative; the states of the same
    // value give bit-identical updates (purity).
    let law = law();
    let path = [
        ([2e-4, 1e-4, 0.0], 0.0),
        ([-2e-3, 3e-3, -1e-3], -1e-3),
        ([1e-4, 0.0, 2e-4], 0.0),
    ];
    for st in run(&law, 10.0, &path) {
        let s = serde_json::to_string(&st).unwrap();
        let back: Ldpm2011State = serde_json::from_str(&s).unwrap();
        assert_eq!(back.regime, st.regime);
        let a = serde_json::to_value(back).unwrap();
        let b = serde_json::to_value(st).unwrap();
        let close = |x: &serde_json::Value, y: &serde_json::Value| {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-15 * x.abs().max(y.abs())
        };
        for (k, v) in a.as_object().unwrap() {
            let w = &b[k];
            match v {
                serde_json::Value::Array(xs) => {
                    for (x, y) in xs.iter().zip(w.as_array().unwrap()) {
                        assert!(close(x, y), "{k}");
                    }
                }
                serde_json::Value::Number(_) => assert!(close(v, w), "{k}"),
                _ => assert_eq!(v, w),
            }
        }
    }
}

/// Walks a facet from the virgin state through the corners of `legs` in straight legs of
/// `substeps` updates each (e_V = 0.4 e_N); returns the trapezoidal work `ℓ Σ ½(σ_old + σ)·Δe`
/// (N/mm), the elastic energy `½ℓ (σ_N²/E0 + (σ_M² + σ_L²)/(αE0))` of the final state (N/mm)
/// and the smallest dissipated energy met on the way (N/mm) with the final one.
fn energy_walk(law: &Ldpm2011, ell: f64, legs: &[[f64; 3]], substeps: usize) -> [f64; 4] {
    let p = law.params();
    let (e0, et) = (p.e0, p.alpha * p.e0);
    let mut st = Ldpm2011State::default();
    let (mut w, mut min_d) = (0.0, 0.0f64);
    let mut from = [0.0; 3];
    for to in legs {
        for k in 1..=substeps {
            let f = k as f64 / substeps as f64;
            let e = [0, 1, 2].map(|j| from[j] + f * (to[j] - from[j]));
            let n = law.update(&info(ell), &st, &FacetStrain { e, e_v: 0.4 * e[0] });
            for j in 0..3 {
                w += ell * 0.5 * (n.sigma[j] + st.sigma[j]) * (n.e[j] - st.e[j]);
            }
            min_d = min_d.min(n.dissipated);
            st = n;
        }
        from = *to;
    }
    let s = st.sigma;
    let e_el = 0.5 * ell * (s[0] * s[0] / e0 + (s[1] * s[1] + s[2] * s[2]) / et);
    [w, e_el, min_d, st.dissipated]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// Energy balance of the law (§5.3): along any tension path (e_N > 0, shear of either sign,
    /// through softening and unloading) the work done on the facet equals the elastic energy
    /// left plus the dissipated energy, W = E_el + D (the trapezoidal bookkeeping makes this
    /// exact per step while the moduli are E0 and αE0), and D never decreases below 0.
    #[test]
    fn work_is_elastic_energy_plus_dissipation_in_tension(
        legs in prop::collection::vec(
            (1e-7..8e-4f64, -2e-3..2e-3f64, -2e-3..2e-3f64).prop_map(|(n, m, l)| [n, m, l]),
            1..12,
        ),
        ell in 2.0..40.0f64,
    ) {
        let [w, e_el, min_d, d] = energy_walk(&law(), ell, &legs, 200);
        let scale = w.abs().max(e_el).max(d.abs()).max(1e-12);
        prop_assert!((w - e_el - d).abs() <= 1e-9 * scale, "W {w} E_el {e_el} D {d}");
        prop_assert!(min_d >= -1e-9 * scale, "D reached {min_d} (scale {scale})");
    }

    /// The second law along resolved paths of every kind (tension, shear reversal, crossings,
    /// compression with the cap and friction): the dissipated energy stays ≥ 0. Steps of
    /// ≤ 1e-5 strain (a sixth of ε0 here); see the next test for coarse steps.
    #[test]
    fn dissipation_is_never_negative_on_resolved_paths(
        legs in prop::collection::vec(
            (-6e-3..8e-4f64, -2e-3..2e-3f64, -2e-3..2e-3f64).prop_map(|(n, m, l)| [n, m, l]),
            1..12,
        ),
        ell in 2.0..40.0f64,
    ) {
        let [w, e_el, min_d, d] = energy_walk(&law(), ell, &legs, 200);
        let scale = w.abs().max(e_el).max(d.abs()).max(1e-12);
        prop_assert!(min_d >= -1e-7 * scale, "D reached {min_d} (W {w}, E_el {e_el}, D {d})");
    }
}

/// The trapezoidal dissipation is a step-size approximation: one step of 1.5e-3 shear strain
/// (≈ 20 ε0) from the virgin state and its reversal give a negative D, which the same path in
/// 200 substeps per leg does not (why the tests above resolve their paths).
#[test]
fn coarse_steps_can_make_the_trapezoidal_dissipation_negative() {
    let legs = [
        [1e-7, 0.0, 1.4861589536706047e-3],
        [4.5084494935439956e-4, 0.0, -1.5569239202672578e-3],
    ];
    let [_, _, min_coarse, _] = energy_walk(&law(), 2.0, &legs, 1);
    let [_, _, min_fine, _] = energy_walk(&law(), 2.0, &legs, 200);
    assert!(min_coarse < -1e-4, "{min_coarse}");
    // Round-off only (the elastic first substeps dissipate ±1e-19 N/mm).
    assert!(min_fine > -1e-12, "{min_fine}");
}
