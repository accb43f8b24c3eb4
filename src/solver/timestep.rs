//! Stable time step of the explicit scheme (formulation §7.1).
//!
//! Central differences are stable for `Δt ≤ 2/ω_max`, `ω_max² = λ_max(M⁻¹K)`. Two estimates:
//! - [`gershgorin_omega_max`]: an upper bound on ω_max from Gershgorin discs of `M_L⁻¹ K` built
//!   facet by facet (`Σ_b |K_f,ab|` added to the row of DOF a, divided by its lumped mass), with
//!   the normal modulus `max(E_N, E_max)` ([`crate::law::FacetLaw::max_normal_modulus`]) — so the
//!   step `safety·2/ω_max` is always on the safe side;
//! - [`power_omega_max`]: the actual ω_max of the unconstrained model by power iteration on
//!   `M^{-1/2} K M^{-1/2}` (for checks and tests).

use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::Mat6;
use crate::mechanics::{Model, Tangent};

/// Upper bound of the highest circular frequency ω_max (rad/s) of `M_L⁻¹ K` (Gershgorin),
/// with the lumped masses of the model.
pub fn gershgorin_omega_max<L: FacetLaw>(model: &Model<L>) -> f64 {
    let m: Vec<f64> = model.masses().lumped_dofs();
    gershgorin_omega_max_with(model, &m)
}

/// As [`gershgorin_omega_max`] with the given diagonal masses per DOF (6 per node, node-major).
pub fn gershgorin_omega_max_with<L: FacetLaw>(model: &Model<L>, mass: &[f64]) -> f64 {
    let rows = gershgorin_rows(model);
    let mut w2: f64 = 0.0;
    for (r, m) in rows.iter().zip(mass) {
        w2 = w2.max(r / m);
    }
    w2.sqrt()
}

/// Gershgorin row sums `r_a = Σ_b |K_ab|` of the [`Tangent::MaxNormal`] stiffness per DOF
/// (6 per node, node-major; N/mm on translations, N·mm on rotations, mixed off-diagonal
/// terms included), gathered facet by facet in facet order (deterministic). With the lumped
/// mass `m_a` of DOF a, `ω_max² ≤ max_a r_a/m_a`.
pub fn gershgorin_rows<L: FacetLaw>(model: &Model<L>) -> Vec<f64> {
    let nn = model.n_nodes();
    let mut rows = vec![0.0; 6 * nn];
    for k in 0..model.n_facets() {
        let kf = model.facet_stiffness(k, Tangent::MaxNormal);
        for a in 0..12 {
            let mut s = 0.0;
            for b in 0..12 {
                s += kf[(a, b)].abs();
            }
            rows[model.facet_dof(k, a)] += s;
        }
    }
    rows
}

/// Per-node mass factors of selective mass scaling: the smallest `f_n ≥ 1` such that every
/// DOF a of node n meets `r_a/(f_n m_a) ≤ omega_sq` (`rows` from [`gershgorin_rows`], `mass`
/// the lumped masses per DOF, t and t·mm², `omega_sq` the admissible ω_max², rad²/s²). The
/// same factor scales the node's translational mass and rotational inertias, so the node's
/// inertia shape is kept. A node that already meets the bound keeps `f_n = 1` exactly; a
/// raised factor carries a relative margin of 1e-12 against rounding. Errors on a DOF with
/// stiffness but no positive mass, or on `omega_sq` not finite and > 0.
pub fn selective_mass_factors(rows: &[f64], mass: &[f64], omega_sq: f64) -> Result<Vec<f64>> {
    check_positive("omega_sq", omega_sq)?;
    if rows.len() != mass.len() || !rows.len().is_multiple_of(6) {
        return Err(Error::Invalid(format!(
            "selective_mass_factors: {} rows for {} masses",
            rows.len(),
            mass.len()
        )));
    }
    let mut out = Vec::with_capacity(rows.len() / 6);
    for (n, (r, m)) in rows.chunks_exact(6).zip(mass.chunks_exact(6)).enumerate() {
        let mut f: f64 = 1.0;
        for d in 0..6 {
            if r[d] <= 0.0 {
                continue;
            }
            if !(m[d].is_finite() && m[d] > 0.0) {
                return Err(Error::param(
                    &format!("mass of node {n} DOF {d}"),
                    m[d],
                    "selective mass scaling needs a finite mass > 0 on every stiff DOF",
                ));
            }
            let need = r[d] / (omega_sq * m[d]);
            if need > f {
                f = need;
            }
        }
        out.push(if f > 1.0 { f * (1.0 + 1e-12) } else { 1.0 });
    }
    Ok(out)
}

/// Stable time step estimate `safety · 2/ω_max` (s) with the Gershgorin bound; `safety` in
/// (0, 1]. Infinite for a model without stiffness.
pub fn stable_time_step<L: FacetLaw>(model: &Model<L>, safety: f64) -> Result<f64> {
    crate::error::check_range("safety", safety, f64::MIN_POSITIVE, 1.0)?;
    let w = gershgorin_omega_max(model);
    Ok(if w > 0.0 {
        safety * 2.0 / w
    } else {
        f64::INFINITY
    })
}

/// Highest circular frequency ω_max (rad/s) of the unconstrained model, `sqrt(λ_max(M_L⁻¹K))`
/// with `K` the [`Tangent::MaxNormal`] stiffness, by power iteration on `M^{-1/2} K M^{-1/2}`
/// (at most `max_iter` iterations, stopping when the Rayleigh quotient changes by less than
/// `tol`, relative). The start vector is deterministic.
pub fn power_omega_max<L: FacetLaw>(model: &Model<L>, max_iter: usize, tol: f64) -> Result<f64> {
    check_positive("tol", tol)?;
    let k = model.assemble_stiffness(Tangent::MaxNormal);
    let n = k.nrows;
    if n == 0 {
        return Err(Error::Invalid("power_omega_max: empty model".into()));
    }
    let s: Vec<f64> = (0..n)
        .map(|i| 1.0 / model.masses().lumped[i / 6][i % 6].sqrt())
        .collect();
    // Deterministic, non-symmetric start vector (SplitMix-like hash).
    let mut x: Vec<f64> = (0..n as u64)
        .map(|i| {
            let mut z = i
                .wrapping_mul(0x9E3779B97F4A7C15)
                .wrapping_add(0x632BE59BD9B4E019);
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut y = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut lambda = 0.0;
    for _ in 0..max_iter {
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            return Err(Error::Invalid(
                "power_omega_max: iteration broke down".into(),
            ));
        }
        for xi in x.iter_mut() {
            *xi /= norm;
        }
        for i in 0..n {
            tmp[i] = s[i] * x[i];
        }
        k.mul_vec(&tmp, &mut y)?;
        for i in 0..n {
            y[i] *= s[i];
        }
        let new: f64 = x.iter().zip(&y).map(|(a, b)| a * b).sum();
        std::mem::swap(&mut x, &mut y);
        if (new - lambda).abs() <= tol * new.abs() {
            lambda = new;
            break;
        }
        lambda = new;
    }
    Ok(lambda.max(0.0).sqrt())
}

/// Square of the highest circular frequency (rad²/s²) of a rigid tie's spring on its own
/// body mass: `λ_max(K_ff, M_ff)` over the body DOFs marked `free` (`M_ff` symmetric positive
/// definite, by Cholesky; 0 if it is not, or no DOF is free). With the tied nodes' masses
/// included in `mass`, `ω² ≤ ω_lattice² + this` bounds the tied system (see docs/solver.md).
pub fn tie_omega_sq(mass: &Mat6, stiffness: &Mat6, free: &[bool; 6]) -> f64 {
    let mut m = *mass;
    let mut k = *stiffness;
    for d in (0..6).filter(|&d| !free[d]) {
        for j in 0..6 {
            m[(d, j)] = 0.0;
            m[(j, d)] = 0.0;
            k[(d, j)] = 0.0;
            k[(j, d)] = 0.0;
        }
        m[(d, d)] = 1.0;
    }
    let Some(ch) = m.cholesky() else { return 0.0 };
    let l = ch.l();
    let Some(li) = l.try_inverse() else {
        return 0.0;
    };
    let c = li * k * li.transpose();
    let c = (c + c.transpose()) * 0.5;
    c.symmetric_eigenvalues().max().max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selective_factors_closed_form() {
        // Node 0: DOF 0 needs r/(ω² m) = 8/(2·1) = 4, DOF 3 needs 6/(2·0.5) = 6 → f = 6.
        // Node 1: every DOF already meets r ≤ ω² m → exactly 1.
        let rows = [8.0, 1.0, 0.0, 6.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.5, 0.5, 0.5];
        let mass = [
            1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 0.25, 0.25, 0.25,
        ];
        let f = selective_mass_factors(&rows, &mass, 2.0).unwrap();
        assert_eq!(f.len(), 2);
        assert!((f[0] - 6.0).abs() <= 1e-11 * 6.0 && f[0] >= 6.0, "{}", f[0]);
        assert_eq!(f[1], 1.0);
        // After scaling, every row meets the bound.
        for (n, fac) in f.iter().enumerate() {
            for d in 0..6 {
                let i = 6 * n + d;
                assert!(rows[i] / (fac * mass[i]) <= 2.0);
            }
        }
    }

    #[test]
    fn selective_factors_refuse_bad_input() {
        let rows = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut mass = [1.0; 6];
        for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            match selective_mass_factors(&rows, &mass, w) {
                Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "omega_sq"),
                other => panic!("{other:?}"),
            }
        }
        mass[0] = 0.0;
        assert!(selective_mass_factors(&rows, &mass, 1.0).is_err());
        // A massless DOF without stiffness is left alone.
        let rows = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(
            selective_mass_factors(&rows, &mass, 1.0).unwrap(),
            vec![1.0]
        );
        assert!(selective_mass_factors(&rows[..5], &mass[..5], 1.0).is_err());
    }
}
