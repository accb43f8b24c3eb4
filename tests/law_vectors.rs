//! The facet-law test vectors of formulation §9.3 ([P2] Section 3 set, ℓ = 10 mm) and §9.4
//! (jax-ldpm `examples/constitutive` set).
//!
//! Tolerances, stated per check:
//! - `table(x, "2.1874")`: the spec prints rounded values, so the check is
//!   |x − ref| ≤ 0.5 unit of the last printed digit (+1e-12 slack); for values printed with 6 or
//!   more significant digits this is tighter than 1e-6 relative;
//! - `rel(x, y, tol)`: relative difference against a closed form of the spec (tol given inline,
//!   1e-6 or tighter unless said otherwise).

use ldpm::law::{
    FacetInfo, FacetLaw, FacetStrain, LawVariants, Ldpm2011, Ldpm2011Params, Ldpm2011State,
};
use std::f64::consts::PI;

/// Checks `x` against a value printed in the spec with its printed precision.
#[track_caller]
fn table(x: f64, printed: &str) {
    table_ulps(x, printed, 0.5);
}

/// As [`table`], with a tolerance of `ulps` units of the last printed digit.
#[track_caller]
fn table_ulps(x: f64, printed: &str, ulps: f64) {
    let reference: f64 = printed.parse().unwrap();
    let (mantissa, exp) = match printed.find(['e', 'E']) {
        Some(i) => (&printed[..i], printed[i + 1..].parse::<i32>().unwrap()),
        None => (printed, 0),
    };
    let decimals = mantissa.find('.').map_or(0, |i| mantissa.len() - i - 1) as i32;
    let tol = ulps * 10f64.powi(exp - decimals) + 1e-12;
    assert!(
        (x - reference).abs() <= tol,
        "got {x}, spec {printed} (tolerance {tol:e})"
    );
}

#[track_caller]
fn rel(x: f64, y: f64, tol: f64) {
    let d = (x - y).abs() / y.abs().max(1e-300);
    assert!(
        d <= tol,
        "got {x}, expected {y}: relative difference {d:e} > {tol:e}"
    );
}

fn info(ell: f64) -> FacetInfo {
    FacetInfo {
        length: ell,
        area: 1.0,
    }
}

/// Drives a law through a path of strains `(e, e_V)`, returning every state.
fn drive(law: &Ldpm2011, ell: f64, path: &[([f64; 3], f64)]) -> Vec<Ldpm2011State> {
    let mut st = Ldpm2011State::default();
    path.iter()
        .map(|&(e, e_v)| {
            st = law.update(&info(ell), &st, &FacetStrain { e, e_v });
            st
        })
        .collect()
}

/// Integer-indexed ramp of a scalar from `a` to `b` in steps of about `h` (endpoints included,
/// first point excluded).
fn ramp(a: f64, b: f64, h: f64) -> Vec<f64> {
    let n = ((b - a).abs() / h).round() as usize;
    (1..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

fn sec3() -> Ldpm2011 {
    Ldpm2011::new(Ldpm2011Params::cusatis2011_sec3()).unwrap()
}

/// Value of the state at the path point whose strain component `c` equals `x` (to 1e-12).
fn at(path: &[([f64; 3], f64)], states: &[Ldpm2011State], c: usize, x: f64) -> Ldpm2011State {
    let i = path
        .iter()
        .position(|(e, _)| (e[c] - x).abs() < 1e-12)
        .unwrap_or_else(|| panic!("strain {x} not on path"));
    states[i]
}

// ---------------------------------------------------------------------------------- §9.3

#[test]
fn sec3_sigma0_values_and_parabola() {
    let law = sec3();
    let p = law.params();
    let refs = ["21.762", "8.99516", "5.51619", "4.33667", "4.03"];
    for (k, r) in refs.iter().enumerate() {
        let w = k as f64 * PI / 8.0;
        let s0 = law.sigma0(w, p.sigma_t);
        table(s0, r);
        // σ_N/σ_t + (σ_T/σ_s)² = 1 with σ_N = σ0 sin ω, σ_T = √α σ0 cos ω (1e-12 absolute).
        let sn = s0 * w.sin();
        let stt = p.alpha.sqrt() * s0 * w.cos();
        let env = sn / p.sigma_t + (stt / p.sigma_s()).powi(2);
        assert!((env - 1.0).abs() < 1e-12, "ω = {w}: envelope {env}");
    }
    // limits: σ0(π/2) = σ_t and σ0(0) = σ_s/√α (closed form, 1e-14 relative).
    rel(law.sigma0(PI / 2.0, p.sigma_t), p.sigma_t, 1e-14);
    rel(
        law.sigma0(0.0, p.sigma_t),
        p.sigma_s() / p.alpha.sqrt(),
        1e-14,
    );
}

#[test]
fn sec3_ht_values() {
    let law = sec3();
    for (ell, r) in [
        (5.0, "3804.17"),
        (10.0, "7954.18"),
        (20.0, "17499.2"),
        (50.0, "62497.1"),
    ] {
        let (st, ht) = law.tensile_strength_and_modulus(ell);
        assert_eq!(st, 4.03);
        table(ht, r);
    }
}

fn tension_path(to: f64) -> Vec<([f64; 3], f64)> {
    ramp(0.0, to, 1e-6)
        .into_iter()
        .map(|e| ([e, 0.0, 0.0], 0.0))
        .collect()
}

#[test]
fn sec3_pure_tension() {
    let law = sec3();
    let p = *law.params();
    let path = tension_path(4e-4);
    let s = drive(&law, 10.0, &path);
    let refs = [
        (5e-5, "2.1874"),
        (1e-4, "3.96779"),
        (1.5e-4, "3.59493"),
        (2e-4, "3.25710"),
        (3e-4, "2.67370"),
        (4e-4, "2.19479"),
    ];
    let ht = p.h_t(10.0);
    let eps0 = p.sigma_t / p.e0;
    // The spec prints ε0 = 9.2117e-5; σ_t/E0 = 4.03/43748 = 9.21185e-5, so the printed value is
    // 1.5 units of its last digit low (a rounding slip in the spec): checked to 2 units.
    table_ulps(eps0, "9.2117e-5", 2.0);
    for (e, r) in refs {
        let st = at(&path, &s, 0, e);
        table(st.sigma[0], r);
        assert_eq!(st.sigma[1], 0.0);
        // closed form (1e-12 relative): elastic below ε0, σ_t exp(−H_t(e − ε0)/σ_t) above.
        let cf = if e <= eps0 {
            p.e0 * e
        } else {
            p.sigma_t * (-ht * (e - eps0) / p.sigma_t).exp()
        };
        rel(st.sigma[0], cf, 1e-12);
    }
    // peak σ_t (closed form: max over the path ≤ σ_t, attained within one step of ε0).
    let peak = s.iter().map(|x| x.sigma[0]).fold(0.0, f64::max);
    assert!(peak <= p.sigma_t * (1.0 + 1e-14));
    rel(peak, p.sigma_t, 1e-2);
}

#[test]
fn sec3_tension_shear_pi_over_8() {
    let law = sec3();
    let p = *law.params();
    let w = PI / 8.0;
    let k = 1.0 / (w.tan() * p.alpha.sqrt());
    let path: Vec<_> = ramp(0.0, 4e-4, 1e-6)
        .into_iter()
        .map(|en| ([en, k * en, 0.0], 0.0))
        .collect();
    let s = drive(&law, 10.0, &path);
    let refs = [
        (2e-5, "0.87496", "1.05617"),
        (6e-5, "2.62488", "3.16851"),
        (1e-4, "3.31618", "4.00298"),
        (2e-4, "2.78345", "3.35993"),
        (4e-4, "1.96100", "2.36713"),
    ];
    for (en, rn, rm) in refs {
        let st = at(&path, &s, 0, en);
        table(st.sigma[0], rn);
        table(st.sigma[1], rm);
    }
    // peak effective strain ε0(π/8) = σ0(π/8)/E0 = 2.0561e-4, e_N = ε0 sin ω = 7.868e-5.
    let eps0 = law.sigma0(w, p.sigma_t) / p.e0;
    table(eps0, "2.0561e-4");
    table(eps0 * w.sin(), "7.868e-5");
}

#[test]
fn sec3_pure_shear() {
    let law = sec3();
    let p = *law.params();
    let path: Vec<_> = ramp(0.0, 3e-3, 1e-6)
        .into_iter()
        .map(|em| ([0.0, em, 0.0], 0.0))
        .collect();
    let s = drive(&law, 10.0, &path);
    table(p.alpha * p.e0, "10937");
    let e_y = p.sigma_s() / (p.alpha * p.e0);
    table(e_y, "9.9488e-4");
    for (e, st) in path.iter().zip(&s) {
        assert_eq!(st.sigma[0], 0.0);
        let cf = (p.alpha * p.e0 * e.0[1]).min(p.sigma_s());
        rel(st.sigma[1], cf, 1e-12);
    }
    table(s.last().unwrap().sigma[1], "10.881");
}

fn compression(law: &Ldpm2011, ratio: f64, to: f64) -> (Vec<([f64; 3], f64)>, Vec<Ldpm2011State>) {
    let path: Vec<_> = ramp(0.0, to, 1e-6)
        .into_iter()
        .map(|en| ([en, 0.0, 0.0], en / ratio))
        .collect();
    let s = drive(law, 10.0, &path);
    (path, s)
}

#[test]
fn sec3_compression_ev_equal_en_both_variants() {
    let refs = [
        (-1e-3, "-43.748"),
        (-3e-3, "-131.244"),
        (-4e-3, "-159.997"),
        (-6e-3, "-194.995"),
        (-8e-3, "-230.976"),
        (-1e-2, "-272.864"),
        (-1.5e-2, "-413.899"),
    ];
    for v in [LawVariants::default(), LawVariants::legacy_2011()] {
        let law = Ldpm2011::with_variants(Ldpm2011Params::cusatis2011_sec3(), v).unwrap();
        let (path, s) = compression(&law, 1.0, -1.5e-2);
        for (e, r) in refs {
            table(at(&path, &s, 0, e).sigma[0], r);
        }
    }
    let p = Ldpm2011Params::cusatis2011_sec3();
    table(p.eps_c0(), "3.4287e-3");
    table(p.kappa_c0 * p.eps_c0(), "6.857e-3");
    // σ_c1 = σ_c0 + (ε_c1 − ε_c0) H_c0 = 210 (e_D = 0): printed "210".
    table(
        p.sigma_c0 + (p.kappa_c0 - 1.0) * p.eps_c0() * p.h_c0_ratio * p.e0,
        "210",
    );
}

#[test]
fn sec3_compression_ev_en_over_2p1() {
    let new = sec3();
    let old = Ldpm2011::with_variants(
        Ldpm2011Params::cusatis2011_sec3(),
        LawVariants::legacy_2011(),
    )
    .unwrap();
    let (path, s_new) = compression(&new, 2.1, -1.5e-2);
    let (_, s_old) = compression(&old, 2.1, -1.5e-2);
    for e in [-3.43e-3, -4e-3, -5e-3, -6e-3] {
        table(at(&path, &s_new, 0, e).sigma[0], "-150");
        table(at(&path, &s_old, 0, e).sigma[0], "-150");
    }
    for (e, rn, ro) in [
        (-8e-3, "-156.444", "-154.442"),
        (-1e-2, "-171.309", "-165.553"),
        (-1.5e-2, "-205.350", "-193.359"),
    ] {
        let sn = at(&path, &s_new, 0, e).sigma[0];
        // The spec prints −156.444 at −8e-3 where the closed form below gives −156.44451 (which
        // rounds to −156.445): that entry is checked to 1 unit of its last digit, the others to
        // half a unit.
        table_ulps(sn, rn, if e == -8e-3 { 1.0 } else { 0.5 });
        table(at(&path, &s_old, 0, e).sigma[0], ro);
        // closed form of σ_bc (implementation H_c and r_DV), 1e-12 relative.
        let p = Ldpm2011Params::cusatis2011_sec3();
        let (ev, ed) = (e / 2.1, e - e / 2.1);
        let ec0 = p.eps_c0();
        let r_dv = -ed.abs() / (ev - 0.1 * ec0);
        let hc = (p.h_c0_ratio - p.h_c1_ratio) * p.e0
            / (1.0 + p.kappa_c2 * (r_dv - p.kappa_c1).max(0.0))
            + p.h_c1_ratio * p.e0;
        let x = -ev;
        let ec1 = p.kappa_c0 * ec0;
        let sbc = if x <= ec1 {
            p.sigma_c0 + (x - ec0).max(0.0) * hc
        } else {
            let sc1 = p.sigma_c0 + (ec1 - ec0) * hc;
            sc1 * ((x - ec1) * hc / sc1).exp()
        };
        rel(sn, -sbc, 1e-12);
    }
    // §6.7: H_c = 15 983 (implementation) vs 11 666 (2011) MPa at e_N = −0.01, e_V = e_N/2.1.
    {
        let p = Ldpm2011Params::cusatis2011_sec3();
        let (ev, ed): (f64, f64) = (-0.01 / 2.1, -0.01 + 0.01 / 2.1);
        let r_impl = -ed.abs() / (ev - 0.1 * p.eps_c0());
        let h_impl = 0.3 * p.e0 / (1.0 + 5.0 * (r_impl - 1.0).max(0.0)) + 0.1 * p.e0;
        let h_2011 = 0.4 * p.e0 / (1.0 + 5.0 * (ed / ev - 1.0).max(0.0));
        table(h_impl, "15983");
        table(h_2011, "11666");
    }
}

#[test]
fn sec3_compression_load_unload_reload() {
    let law = sec3();
    let mut path = Vec::new();
    for e in ramp(0.0, -8e-3, 1e-6) {
        path.push(([e, 0.0, 0.0], e));
    }
    let n_load = path.len();
    for e in ramp(-8e-3, 0.0, 1e-6) {
        path.push(([e, 0.0, 0.0], e));
    }
    let n_unload = path.len();
    for e in ramp(0.0, -8e-3, 1e-6) {
        path.push(([e, 0.0, 0.0], e));
    }
    let s = drive(&law, 10.0, &path);
    table(s[n_load - 1].sigma[0], "-230.976");
    let un = &path[n_load..n_unload];
    let sun = &s[n_load..n_unload];
    table(at(un, sun, 0, -6e-3).sigma[0], "-143.480");
    table(at(un, sun, 0, -4e-3).sigma[0], "-55.984");
    table(at(un, sun, 0, -3e-3).sigma[0], "-12.236");
    assert_eq!(at(un, sun, 0, 0.0).sigma[0], 0.0);
    let re = &path[n_unload..];
    let sre = &s[n_unload..];
    table(at(re, sre, 0, -4e-3).sigma[0], "-159.997");
    table(at(re, sre, 0, -8e-3).sigma[0], "-230.976");
}

#[test]
fn sec3_friction_cap() {
    let law = sec3();
    let mut path = vec![([-1e-3, 0.0, 0.0], -1e-3)];
    for em in ramp(0.0, 3e-3, 1e-6) {
        path.push(([-1e-3, em, 0.0], -1e-3));
    }
    let s = drive(&law, 10.0, &path);
    table(s[0].sigma[0], "-43.748");
    table(at(&path, &s, 1, 5e-4).sigma[1], "5.4685");
    table(at(&path, &s, 1, 1e-3).sigma[1], "10.937");
    let last = s.last().unwrap();
    table(last.sigma[1], "19.31923");
    table(last.sigma[0], "-43.748");
    // closed form of σ_bs at σ_N = −E0·1e-3 (1e-12 relative).
    let p = law.params();
    let sn = -p.e0 * 1e-3;
    let sbs = p.sigma_s() + p.mu_0 * p.sigma_n0 * (1.0 - (sn / p.sigma_n0).exp());
    rel(last.sigma[1], sbs, 1e-12);
}

#[test]
fn sec3_cyclic_tension_kt() {
    let p0 = Ldpm2011Params::cusatis2011_sec3();
    let e0 = p0.e0;
    // integer strain grid k·1e-6: load 0..300, unload 299..0, reload 1..400.
    let ks: Vec<i64> = (1..=300).chain((0..300).rev()).chain(1..=400).collect();
    let path: Vec<_> = ks
        .iter()
        .map(|&k| ([k as f64 * 1e-6, 0.0, 0.0], 0.0))
        .collect();
    let (un0, re0) = (300, 600); // index where unloading / reloading starts
    for kt in [0.0, 0.5, 1.0] {
        let law = Ldpm2011::new(Ldpm2011Params { k_t: kt, ..p0 }).unwrap();
        let s = drive(&law, 10.0, &path);
        table(s[un0 - 1].sigma[0], "2.67370");
        // unloading with slope E0 to zero at e = 3e-4 − σ(3e-4)/E0 = 2.389e-4.
        let e_zero = 3e-4 - s[un0 - 1].sigma[0] / e0;
        table(e_zero, "2.389e-4");
        for i in un0..re0 {
            let e = path[i].0[0];
            let cf = (s[un0 - 1].sigma[0] - e0 * (3e-4 - e)).max(0.0);
            assert!((s[i].sigma[0] - cf).abs() < 1e-9, "unload kt={kt} e={e}");
        }
        let reload = &path[re0..];
        let sre = &s[re0..];
        let sig = |e: f64| at(reload, sre, 0, e).sigma[0];
        match kt {
            0.0 => table(sig(1e-4), "2.67370"),
            0.5 => {
                // stays 0 up to ≈ 1.19e-4 (= k_t · 2.389e-4).
                assert_eq!(sig(1.19e-4), 0.0);
                assert!(sig(1.2e-4) > 0.0);
                table(sig(1.5e-4), "1.35619");
            }
            _ => {
                assert_eq!(sig(2.38e-4), 0.0);
                assert!(sig(2.39e-4) > 0.0);
            }
        }
        table(sig(3e-4), "2.67370");
        table(sig(4e-4), "2.19479");
    }
}

/// ℓ∫σ de over pure tension to full softening (trapezoid, step h), and the dissipated-energy field.
fn tension_energy(law: &Ldpm2011, ell: f64, to: f64, h: f64) -> (f64, f64) {
    let n = (to / h).round() as usize;
    let mut st = Ldpm2011State::default();
    let mut w = 0.0;
    for k in 1..=n {
        let e = to * k as f64 / n as f64;
        let old = st;
        st = law.update(
            &info(ell),
            &st,
            &FacetStrain {
                e: [e, 0.0, 0.0],
                e_v: 0.0,
            },
        );
        w += 0.5 * (st.sigma[0] + old.sigma[0]) * (e - old.e[0]);
    }
    (ell * w, Ldpm2011::dissipated_energy(&st))
}

#[test]
fn sec3_fracture_energy_for_several_lengths() {
    let law = sec3();
    let gt = law.params().g_t();
    table(gt, "0.0222743");
    for ell in [5.0, 10.0, 40.0] {
        let (w, d) = tension_energy(&law, ell, 0.02, 1e-7);
        rel(w, gt, 1e-6);
        rel(d, gt, 1e-6);
    }
}

#[test]
fn long_facet_guard_keeps_fracture_energy() {
    // ℓ ≥ χ l_t: σ_t' = σ_t √(χ l_t/ℓ), H_t = 2E0/(1/χ − 1); dissipated energy stays G_t (§6.2,
    // derived in closed form). Trapezoid step 5e-10, tolerance 1e-5.
    let law = sec3();
    let p = *law.params();
    for ell in [150.0, 300.0] {
        let (st, ht) = law.tensile_strength_and_modulus(ell);
        rel(st, p.sigma_t * (0.99 * p.l_t / ell).sqrt(), 1e-14);
        rel(ht, 2.0 * p.e0 / (1.0 / 0.99 - 1.0), 1e-12);
        let (w, d) = tension_energy(&law, ell, 1e-4, 5e-10);
        rel(w, p.g_t(), 1e-5);
        rel(d, p.g_t(), 1e-5);
    }
}

// ---------------------------------------------------------------------------------- §9.4

fn jx(e0: f64) -> Ldpm2011 {
    let p = Ldpm2011Params {
        rho: 2.4e-9,
        e0,
        alpha: 0.25,
        sigma_t: 3.0,
        l_t: 100.0,
        r_st: 1.5,
        n_t: 0.2,
        k_t: 0.5,
        sigma_c0: 100.0,
        h_c0_ratio: 0.6,
        h_c1_ratio: 0.1,
        kappa_c0: 4.0,
        kappa_c1: 1.0,
        kappa_c2: 5.0,
        kappa_c3: 0.1,
        beta: 0.0,
        e_d_ratio: 2.0,
        mu_0: 0.2,
        mu_inf: 0.0,
        sigma_n0: 600.0,
        r_s: 0.0,
        elastic_only: false,
    };
    Ldpm2011::new(p).unwrap()
}

#[test]
fn jx_tension_and_pi_over_8() {
    let law = jx(30000.0);
    table(law.tensile_strength_and_modulus(10.0).1, "6666.67");
    let path = tension_path(1e-3);
    let s = drive(&law, 10.0, &path);
    for (e, r) in [
        (1e-4, "3.0"),
        (2e-4, "2.40221"),
        (5e-4, "1.23334"),
        (1e-3, "0.40601"),
    ] {
        table(at(&path, &s, 0, e).sigma[0], r);
    }
    let w = PI / 8.0;
    let k = 1.0 / (w.tan() * 0.5);
    let path: Vec<_> = ramp(0.0, 1e-3, 1e-6)
        .into_iter()
        .map(|en| ([en, k * en, 0.0], 0.0))
        .collect();
    let s = drive(&law, 10.0, &path);
    for (e, rn, rm) in [
        (5e-5, "1.5", "1.81066"),
        (1e-4, "1.92222", "2.32032"),
        (2e-4, "1.50639", "1.81837"),
        (1e-3, "0.2143", "0.25868"),
    ] {
        let st = at(&path, &s, 0, e);
        table(st.sigma[0], rn);
        table(st.sigma[1], rm);
    }
}

#[test]
fn jx_compression_load_unload_reload() {
    // The printed strains −3.333e-3 and −6.667e-3 are 2ε_c0 and 4ε_c0 = ε_c1 (ε_c0 = 1/600);
    // the path uses those exact values, on a grid of n steps each.
    let law = jx(60000.0);
    let ec0 = 100.0 / 60000.0;
    let mut path = Vec::new();
    let seg = |a: f64, b: f64, n: usize, path: &mut Vec<([f64; 3], f64)>| {
        for k in 1..=n {
            let e = a + (b - a) * k as f64 / n as f64;
            path.push(([e, 0.0, 0.0], e));
        }
    };
    seg(0.0, -2.0 * ec0, 3000, &mut path);
    let i_load1 = path.len() - 1;
    seg(-2.0 * ec0, -4.0 * ec0, 3000, &mut path);
    let i_load2 = path.len() - 1;
    seg(-4.0 * ec0, -2.0 * ec0, 3000, &mut path);
    let i_unload = path.len() - 1;
    seg(-2.0 * ec0, -7.5e-3, 4200, &mut path);
    let i_r1 = path.len() - 1;
    seg(-7.5e-3, -1.5e-2, 7500, &mut path);
    let i_r2 = path.len() - 1;
    let s = drive(&law, 10.0, &path);
    table(s[i_load1].sigma[0], "-160");
    table(s[i_load2].sigma[0], "-280");
    assert_eq!(s[i_unload].sigma[0], 0.0);
    table(s[i_r1].sigma[0], "-311.666");
    table(s[i_r2].sigma[0], "-817.473");
    assert_eq!(law.max_normal_modulus(), 120000.0);
}

#[test]
fn jx_compression_ev_en_over_2p1() {
    let law = jx(60000.0);
    let (path, s) = compression(&law, 2.1, -1.5e-2);
    for (e, r) in [
        (-1.5e-3, "-90"),
        (-3e-3, "-100"),
        (-7.5e-3, "-156.969"),
        (-1.5e-2, "-252.747"),
    ] {
        table(at(&path, &s, 0, e).sigma[0], r);
    }
}

#[test]
fn jx_shear_cycles_under_compression() {
    let law = jx(60000.0);
    let mut path = vec![([-1e-3, 0.0, 0.0], -1e-3)];
    let legs = [(0.0, 1.5e-2), (1.5e-2, -1.5e-2), (-1.5e-2, 1.5e-2)];
    let mut ends = Vec::new();
    for (a, b) in legs {
        for em in ramp(a, b, 1e-6) {
            path.push(([-1e-3, em, 0.0], -1e-3));
        }
        ends.push(path.len() - 1);
    }
    let s = drive(&law, 10.0, &path);
    table(s[0].sigma[0], "-60");
    table(
        at(&path[..ends[0]], &s[..ends[0]], 1, 7.5e-4).sigma[1],
        "11.25",
    );
    for (i, sign) in ends.iter().zip([1.0, -1.0, 1.0]) {
        table(sign * s[*i].sigma[1], "15.9195");
        table(s[*i].sigma[0], "-60");
    }
}
