//! The LDPM facet law of Cusatis et al. (2011) (formulation §6.2–6.5, variants §6.7).
//!
//! Branches (e = total facet strain, e_T = hypot(e_M, e_L)):
//! - **tension / tension–shear** (e_N > 0, §6.2): effective strain ε = √(e_N² + α e_T²), effective
//!   stress σ̂ = √(σ_N² + σ_T²/α), coupling angle ω = atan2(e_N, √α e_T). Strength
//!   σ0(ω) = 2σ_t/(sin ω + √(sin²ω + 4α cos²ω/r_st²)), softening modulus
//!   H0(ω) = H_s/α + (H_t − H_s/α)(2ω/π)^n_t with H_t = 2E0/(l_t/ℓ − 1) and H_s = r_s E0,
//!   exponential boundary σ_bt = σ0 exp(−H0⟨ε_max − σ0/E0⟩/σ0) on the history maxima (updated
//!   first), the k_t unloading rule, the long-facet guard, and the incremental update
//!   σ̂ = min(σ_bt, max(0, σ̂_old + E0 Δε)), σ = σ̂ (e_N, α e_M, α e_L)/ε;
//! - **compression** (e_N ≤ 0, §6.3): e_D = e_N − e_V, e_DV = e_V + β e_D, the boundary σ_bc
//!   (flat at σ_c0, linear with H_c(r_DV), then exponential), σ_N = min(max(σ_N,old + E_Nc Δe_N,
//!   −σ_bc), 0) with the densified modulus E_Nc = E_d once σ_N,old ≤ −σ_c0;
//! - **friction** (e_N ≤ 0, §6.4): σ_bs = σ_s + (μ0 − μ∞)σ_N0 − μ∞σ_N − (μ0 − μ∞)σ_N0 exp(σ_N/σ_N0)
//!   and a radial return of the elastic shear trial.
//!
//! The step-size rules of §6.5 are applied (switchable through [`LawVariants`]): a step that
//! crosses e_N = 0 from tension into compression is split at the crossing, and e_N ≤ 0 always
//! takes the compression/friction branch (no "ε = 0 ⇒ σ = 0" shortcut).
//!
//! Energy (§5.3): the state accumulates the dissipated energy per unit facet area
//! `ℓ Σ ½(σ_old + σ_new)·Δe_inel` (N/mm) with Δe_inel,N = Δe_N − Δσ_N/E_Nc and
//! Δe_inel,M/L = Δe_M/L − Δσ_M/L/E_T; the crack opening `w = ℓ |e − σ/E|` (mm,
//! E = (E0, αE0, αE0)) is computed from the state when output is written
//! ([`FacetLaw::field_values`]).

use super::params::{FrictionSigmaN, HcVariant, LawVariants, Ldpm2011Params, RdvVariant};
use super::{FacetInfo, FacetLaw, FacetStrain};
use crate::error::Result;
use crate::math::{elementary, Mat3, Vec3};

mod batch;

/// Inputs of the tension branch (§6.2) of one facet step ([`Ldpm2011::tension_strength`]).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TensionIn {
    /// New total strains `[e_N, e_M, e_L]` (e_N ≥ 0).
    pub e: [f64; 3],
    /// Committed history maxima of e_N and e_T.
    pub e_n_max: f64,
    pub e_t_max: f64,
    /// Committed damage index.
    pub damage: f64,
    /// Committed effective strain ε and stress σ̂ (MPa), [`Ldpm2011::eff_old`].
    pub eps_old: f64,
    pub sig_old: f64,
    /// σ_t' (MPa) and 4α(σ_t'/σ_s)² of the edge ([`Ldpm2011::tensile_constants`]).
    pub st: f64,
    pub faq2: f64,
}

/// Results of [`Ldpm2011::tension_strength`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TensionStrength {
    /// e_T = hypot(e_M, e_L) and the new history maxima.
    pub et: f64,
    pub e_n_max: f64,
    pub e_t_max: f64,
    /// Effective strain ε and 1/ε.
    pub eps: f64,
    pub inv_eps: f64,
    /// The strength's denominator e_N + √(e_N² + 4α²(σ_t/σ_s)² e_T²).
    pub d: f64,
    /// σ0(ω) (MPa) and ε0 = σ0/E0.
    pub s0: f64,
    pub eps0: f64,
    /// ε_max² = e_N,max² + α e_T,max².
    pub emax2: f64,
    /// ε_max > ε0: the softening stage applies.
    pub soft: bool,
}

/// Results of [`Ldpm2011::tension_finish`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct TensionOut {
    /// New traction, MPa.
    pub sigma: [f64; 3],
    /// New damage index.
    pub damage: f64,
    /// Effective stress σ̂ (MPa), the elastic trial and the boundary σ_bt (MPa) after the k_t
    /// rule (they decide the [`Regime`], [`tension_regime`]).
    pub sg: f64,
    pub trial: f64,
    pub sbt: f64,
}

/// Inputs of the compression/friction branch (§6.3–6.4) of one facet step
/// ([`Ldpm2011::compression_trial`]).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CompressionIn {
    /// New total strains (e_N ≤ 0).
    pub e: [f64; 3],
    /// Committed strains and traction (MPa).
    pub e_old: [f64; 3],
    pub s_old: [f64; 3],
    /// Committed history maxima of e_N and e_T.
    pub e_n_max: f64,
    pub e_t_max: f64,
}

/// Results of [`Ldpm2011::compression_trial`].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CompressionTrial {
    /// New history maxima.
    pub e_n_max: f64,
    pub e_t_max: f64,
    /// 1/E_Nc of the step (1/MPa).
    pub inv_enc: f64,
    /// Normal trial (MPa) and whether it is below −σ_c0.
    pub trial_n: f64,
    pub beyond: bool,
    /// Shear trial (MPa) and its magnitude.
    pub tm: f64,
    pub tl: f64,
    pub tt: f64,
}

/// Regime of a tension step from σ̂, the elastic trial and σ_bt (MPa).
#[inline(always)]
fn tension_regime(sg: f64, trial: f64, sbt: f64) -> Regime {
    if sg <= 0.0 {
        Regime::TensionOpen
    } else if trial >= sbt {
        Regime::TensionBoundary
    } else {
        Regime::TensionElastic
    }
}

/// Which part of the law produced a state (used by the tangent and for output).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Regime {
    /// Virgin facet, or the elastic-only law.
    #[default]
    Elastic,
    /// Tension branch strictly inside the boundary (0 < σ̂ < σ_bt).
    TensionElastic,
    /// Tension branch on the boundary σ̂ = σ_bt (at peak or softening).
    TensionBoundary,
    /// Tension branch with σ̂ = 0 (open crack, or below the k_t threshold).
    TensionOpen,
    /// Compression/friction branch.
    Compression {
        /// σ_N on the compressive boundary −σ_bc.
        cap: bool,
        /// σ_T on the frictional boundary σ_bs.
        slip: bool,
    },
}

/// Per-facet history of [`Ldpm2011`] (formulation §6, state list).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ldpm2011State {
    /// Total strains `[e_N, e_M, e_L]`, dimensionless.
    pub e: [f64; 3],
    /// Volumetric strain e_V of the facet's tet at the last update, dimensionless.
    pub e_v: f64,
    /// Traction `[σ_N, σ_M, σ_L]`, MPa.
    pub sigma: [f64; 3],
    /// History maximum of e_N (≥ 0).
    pub e_n_max: f64,
    /// History maximum of e_T = hypot(e_M, e_L) (≥ 0).
    pub e_t_max: f64,
    /// Energy dissipated per unit facet area, N/mm (§5.3).
    pub dissipated: f64,
    /// Tensile damage index in [0, 1]: the largest value so far of 1 − σ_bt/σ0(ω) evaluated in the
    /// tension branch (before the k_t rule), i.e. the loss of tensile strength in the current
    /// loading direction.
    pub damage: f64,
    /// Branch of the last update.
    pub regime: Regime,
    /// Effective strain ε and stress σ̂ (MPa) of the last update when it was in the tension
    /// branch (a cache of values recomputable from `e` and `sigma`, §6 state list).
    pub eff: [f64; 2],
}

/// The LDPM 2011 facet law: validated parameters, variants and derived constants.
#[derive(Clone, Debug)]
pub struct Ldpm2011 {
    p: Ldpm2011Params,
    v: LawVariants,
    e_t: f64,
    sigma_s: f64,
    eps_c0: f64,
    eps_c1: f64,
    eps_v0: f64,
    e_d: f64,
    h_c0: f64,
    h_c1: f64,
    h_s: f64,
    sqrt_alpha: f64,
    inv_e0: f64,
    inv_et: f64,
    inv_ed: f64,
    inv_alpha: f64,
    /// 4α (σ_t/σ_s)² for the unguarded strength.
    four_alpha_q2: f64,
    /// 1/σ_N0, 1/MPa.
    inv_sigma_n0: f64,
    /// 0^n_t (1 for n_t = 0, else 0): (2ω/π)^n_t in pure shear.
    zero_pow_nt: f64,
    /// 1/(2σ_t), 1/MPa.
    inv_two_sigma_t: f64,
}

impl Ldpm2011 {
    /// The law with the default (spec) variants; validates the parameters.
    pub fn new(params: Ldpm2011Params) -> Result<Self> {
        Self::with_variants(params, LawVariants::default())
    }

    /// The law with explicit variants; validates parameters and variants.
    pub fn with_variants(params: Ldpm2011Params, variants: LawVariants) -> Result<Self> {
        params.validate()?;
        variants.validate()?;
        let p = params;
        let eps_c0 = p.sigma_c0 / p.e0;
        Ok(Self {
            p,
            v: variants,
            e_t: p.alpha * p.e0,
            sigma_s: p.r_st * p.sigma_t,
            eps_c0,
            eps_c1: p.kappa_c0 * eps_c0,
            eps_v0: p.kappa_c3 * eps_c0,
            e_d: p.e_d_ratio * p.e0,
            h_c0: p.h_c0_ratio * p.e0,
            h_c1: p.h_c1_ratio * p.e0,
            h_s: p.r_s * p.e0,
            sqrt_alpha: p.alpha.sqrt(),
            inv_e0: 1.0 / p.e0,
            inv_et: 1.0 / (p.alpha * p.e0),
            inv_ed: 1.0 / (p.e_d_ratio * p.e0),
            inv_alpha: 1.0 / p.alpha,
            four_alpha_q2: 4.0 * p.alpha / (p.r_st * p.r_st),
            inv_sigma_n0: 1.0 / p.sigma_n0,
            zero_pow_nt: if p.n_t == 0.0 { 1.0 } else { 0.0 },
            inv_two_sigma_t: 1.0 / (2.0 * p.sigma_t),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Ldpm2011Params {
        &self.p
    }

    /// The variants.
    pub fn variants(&self) -> &LawVariants {
        &self.v
    }

    /// Tensile strength σ0(ω) (MPa) at coupling angle `omega` ∈ [0, π/2] for a tensile strength
    /// `sigma_t` (MPa), shear strength σ_s = r_st σ_t of the parameters (§6.2, stable form).
    pub fn sigma0(&self, omega: f64, sigma_t: f64) -> f64 {
        let (s, c) = omega.sin_cos();
        let q = sigma_t / self.sigma_s;
        Self::sigma0_sc(s, c, sigma_t, 4.0 * self.p.alpha * q * q)
    }

    /// σ0 from sin ω, cos ω, σ_t and `faq2` = 4α (σ_t/σ_s)².
    #[inline(always)]
    fn sigma0_sc(s: f64, c: f64, sigma_t: f64, faq2: f64) -> f64 {
        2.0 * sigma_t / (s + (s * s + faq2 * c * c).sqrt())
    }

    /// Effective tensile strength σ_t' (MPa) and softening modulus H_t (MPa) of an edge of length
    /// `ell` mm, with the long-facet guard of §6.2 when enabled: for ℓ ≥ χ l_t,
    /// σ_t' = σ_t √(χ l_t/ℓ) and H_t = 2E0/(1/χ − 1).
    #[inline]
    pub fn tensile_strength_and_modulus(&self, ell: f64) -> (f64, f64) {
        let (st, ht, _) = self.tensile_constants(ell);
        (st, ht)
    }

    /// (σ_t', H_t, 4α(σ_t'/σ_s)²) for an edge of length `ell`.
    #[inline(always)]
    fn tensile_constants(&self, ell: f64) -> (f64, f64, f64) {
        let p = &self.p;
        let chi = self.v.guard_chi;
        if self.v.long_facet_guard && ell >= chi * p.l_t {
            let st = p.sigma_t * (chi * p.l_t / ell).sqrt();
            let q = st / self.sigma_s;
            (st, 2.0 * p.e0 / (1.0 / chi - 1.0), 4.0 * p.alpha * q * q)
        } else {
            (
                p.sigma_t,
                2.0 * p.e0 * ell / (p.l_t - ell),
                self.four_alpha_q2,
            )
        }
    }

    /// The last step of [`Self::tension_softening`]: exp(−H0 (ε_max − ε0)/σ0) with
    /// H0 = H_s/α + (H_t − H_s/α) f and f = (2ω/π)^n_t (§6.2).
    #[inline(always)]
    fn soften_ratio(&self, ht: f64, inv_s0: f64, eps0: f64, emax: f64, f: f64) -> f64 {
        let hs_a = self.h_s * self.inv_alpha;
        let h0 = hs_a + (ht - hs_a) * f;
        elementary::exp(-h0 * (emax - eps0) * inv_s0)
    }

    /// Tensile boundary σ_bt (MPa, before the k_t rule) for strains `e_n` ≥ 0, `et` = e_T with a
    /// nonzero effective strain and history maxima `(e_n_max, e_t_max)`: the strength and
    /// softening stages of [`Self::tension`].
    fn tensile_boundary(&self, ell: f64, e_n: f64, et: f64, e_n_max: f64, e_t_max: f64) -> f64 {
        let (st, ht, faq2) = self.tensile_constants(ell);
        let x = TensionIn {
            e: [e_n, et, 0.0],
            e_n_max,
            e_t_max,
            st,
            faq2,
            ..TensionIn::default()
        };
        let s = self.tension_strength(&x);
        if s.soft {
            s.s0 * self.tension_softening(e_n, ht, 1.0 / (2.0 * st), &s).0
        } else {
            s.s0
        }
    }

    /// Energy dissipated per unit area after a step (N/mm, §5.3): `dissipated_old + ℓ Σ ½(σ_old +
    /// σ)·Δe_inel` with Δe_inel = Δe − Δσ/E (E = (E_Nc, αE0, αE0), `inv_enc` = 1/E_Nc).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn dissipation(
        &self,
        ell: f64,
        dissipated_old: f64,
        e_old: [f64; 3],
        s_old: [f64; 3],
        e: [f64; 3],
        sig: [f64; 3],
        inv_enc: f64,
    ) -> f64 {
        let mut w = 0.0;
        let inv = [inv_enc, self.inv_et, self.inv_et];
        for i in 0..3 {
            let ds = sig[i] - s_old[i];
            let de_inel = (e[i] - e_old[i]) - ds * inv[i];
            w += 0.5 * (sig[i] + s_old[i]) * de_inel;
        }
        dissipated_old + ell * w
    }

    /// Records the new strain and stress, accumulating the dissipated energy (§5.3).
    /// `inv_enc` = 1/E_Nc.
    #[inline(always)]
    fn commit(&self, ell: f64, st: &mut Ldpm2011State, e: [f64; 3], sig: [f64; 3], inv_enc: f64) {
        st.dissipated = self.dissipation(ell, st.dissipated, st.e, st.sigma, e, sig, inv_enc);
        st.e = e;
        st.sigma = sig;
    }

    /// Crack opening w = ℓ |e − σ/E| (mm, §5.3), E = (E0, αE0, αE0).
    #[inline(always)]
    fn crack_opening(&self, ell: f64, e: [f64; 3], sig: [f64; 3]) -> f64 {
        let wn = e[0] - sig[0] * self.inv_e0;
        let wm = e[1] - sig[1] * self.inv_et;
        let wl = e[2] - sig[2] * self.inv_et;
        ell * (wn * wn + wm * wm + wl * wl).sqrt()
    }

    /// Committed effective strain ε and stress σ̂ (MPa) that the incremental tension update
    /// starts from (§6.2): the cache of a tension state, otherwise recomputed from `e` and σ
    /// (with the compressive parts clamped to zero under the §6.5 split rule).
    #[inline(always)]
    fn eff_old(&self, c: &Ldpm2011State) -> [f64; 2] {
        let a = self.p.alpha;
        if matches!(
            c.regime,
            Regime::TensionElastic | Regime::TensionBoundary | Regime::TensionOpen
        ) {
            c.eff
        } else {
            let (eno, sno) = if self.v.split_at_crossing {
                (c.e[0].max(0.0), c.sigma[0].max(0.0))
            } else {
                (c.e[0], c.sigma[0])
            };
            [
                (eno * eno + a * (c.e[1] * c.e[1] + c.e[2] * c.e[2])).sqrt(),
                (sno * sno + (c.sigma[1] * c.sigma[1] + c.sigma[2] * c.sigma[2]) * self.inv_alpha)
                    .sqrt(),
            ]
        }
    }

    /// Tension branch (§6.2) from `st` to the strain `e` (e_N ≥ 0).
    #[inline(always)]
    fn tension(&self, ell: f64, st: &mut Ldpm2011State, e: [f64; 3]) {
        let a = self.p.alpha;
        let [en, em, el] = e;
        let t2 = em * em + el * el;
        if en * en + a * t2 == 0.0 {
            self.commit(ell, st, e, [0.0; 3], self.inv_e0);
            st.regime = Regime::TensionOpen;
            st.eff = [0.0; 2];
            return;
        }
        let (st_eff, ht, faq2) = self.tensile_constants(ell);
        let [eps_old, sig_old] = self.eff_old(st);
        let x = TensionIn {
            e,
            e_n_max: st.e_n_max,
            e_t_max: st.e_t_max,
            damage: st.damage,
            eps_old,
            sig_old,
            st: st_eff,
            faq2,
        };
        let s = self.tension_strength(&x);
        let (ratio, emax) = if s.soft {
            self.tension_softening(en, ht, 1.0 / (2.0 * st_eff), &s)
        } else {
            (1.0, 0.0)
        };
        let o = self.tension_finish(&x, &s, ratio, emax);
        st.e_n_max = s.e_n_max;
        st.e_t_max = s.e_t_max;
        st.damage = o.damage;
        st.regime = tension_regime(o.sg, o.trial, o.sbt);
        st.eff = [s.eps, o.sg];
        self.commit(ell, st, e, o.sigma, self.inv_e0);
    }

    /// First stage of the tension branch (§6.2), without branches: history maxima, effective
    /// strain ε, strength σ0(ω) = 2σ_t ε/(e_N + √(e_N² + 4α²(σ_t/σ_s)² e_T²)) (the §6.2 form
    /// with sin ω = e_N/ε and cos ω = √α e_T/ε multiplied through by ε) and the test
    /// ε_max > ε0 = σ0/E0 for softening. `x.e` has e_N ≥ 0 and a nonzero ε.
    #[inline(always)]
    pub(super) fn tension_strength(&self, x: &TensionIn) -> TensionStrength {
        let a = self.p.alpha;
        let [en, em, el] = x.e;
        let t2 = em * em + el * el;
        let et = t2.sqrt();
        let e_n_max = x.e_n_max.max(en);
        let e_t_max = x.e_t_max.max(et);
        let eps = (en * en + a * t2).sqrt();
        let inv_eps = 1.0 / eps;
        let d = en + (en * en + x.faq2 * a * t2).sqrt();
        let s0 = 2.0 * x.st * eps / d;
        let eps0 = s0 * self.inv_e0;
        let emax2 = e_n_max * e_n_max + a * e_t_max * e_t_max;
        TensionStrength {
            et,
            e_n_max,
            e_t_max,
            eps,
            inv_eps,
            d,
            s0,
            eps0,
            emax2,
            soft: emax2 > eps0 * eps0,
        }
    }

    /// Softening stage of the tension branch (§6.2) for a facet with ε_max > ε0, without
    /// branches: the ratio σ_bt/σ0 = exp(−H0(ω)(ε_max − ε0)/σ0) with H0 = H_s/α + (H_t −
    /// H_s/α)(2ω/π)^n_t, ω = atan2(e_N, √α e_T), and ε_max. `ht` = H_t (MPa), `inv_two_st` =
    /// 1/(2σ_t') (1/MPa).
    #[inline(always)]
    pub(super) fn tension_softening(
        &self,
        en: f64,
        ht: f64,
        inv_two_st: f64,
        s: &TensionStrength,
    ) -> (f64, f64) {
        let inv_s0 = s.d * s.inv_eps * inv_two_st;
        let emax = s.emax2.sqrt();
        // (2ω/π)^n_t = exp(n_t ln(2ω/π)); exact at the pure-tension and pure-shear ends.
        let omega = elementary::atan2_first_quadrant(en, self.sqrt_alpha * s.et);
        let pw = elementary::exp(self.p.n_t * elementary::ln(omega * std::f64::consts::FRAC_2_PI));
        let f = if s.et == 0.0 {
            1.0
        } else if en == 0.0 {
            self.zero_pow_nt
        } else {
            pw
        };
        (self.soften_ratio(ht, inv_s0, s.eps0, emax, f), emax)
    }

    /// Last stage of the tension branch (§6.2), without branches: damage, the k_t rule and the
    /// incremental update σ̂ = min(σ_bt, max(0, σ̂_old + E0 Δε)). `ratio` = σ_bt/σ0 and `emax` =
    /// ε_max are those of [`Self::tension_softening`] when `s.soft`, and 1 and 0 otherwise (the
    /// boundary is then σ0, the damage unchanged, and the k_t rule, which needs ε_max > σ_bt/E0,
    /// cannot apply).
    #[inline(always)]
    pub(super) fn tension_finish(
        &self,
        x: &TensionIn,
        s: &TensionStrength,
        ratio: f64,
        emax: f64,
    ) -> TensionOut {
        let a = self.p.alpha;
        let [en, em, el] = x.e;
        let sbt0 = s.s0 * ratio;
        let damage = x.damage.max(1.0 - ratio);
        let kt_open = (self.p.k_t > 0.0) & (self.p.k_t * (emax - sbt0 * self.inv_e0) > s.eps);
        let sbt = if kt_open { 0.0 } else { sbt0 };
        let trial = x.sig_old + self.p.e0 * (s.eps - x.eps_old);
        let sg = sbt.min(trial.max(0.0));
        let k = sg * s.inv_eps;
        TensionOut {
            sigma: [k * en, a * k * em, a * k * el],
            damage,
            sg,
            trial,
            sbt,
        }
    }

    /// Compressive boundary σ_bc (MPa, positive) and its slope dσ_bc/dx (x = −e_DV) (§6.3),
    /// without branches on the strain (all three parts are evaluated and one is selected).
    #[inline(always)]
    fn compressive_boundary(&self, e_n: f64, e_v: f64) -> (f64, f64) {
        let p = &self.p;
        let e_d = e_n - e_v;
        let e_dv = e_v + p.beta * e_d;
        // The coupling factor 1 + κ_c2 ⟨r_DV − κ_c1⟩ is carried as a fraction `m / w` (w > 0)
        // so that H_c and H_c/σ_c1 below take one division each, in parallel.
        let (m, w) = match self.v.rdv {
            RdvVariant::Implementation => {
                // r_DV = |e_D| / w with w = ε_V0 − e_V (e_V ≤ 0) or ε_V0 (e_V > 0).
                let u = e_d.abs();
                let w = if e_v <= 0.0 {
                    self.eps_v0 - e_v
                } else {
                    self.eps_v0
                };
                let excess = u - p.kappa_c1 * w;
                let m = w + p.kappa_c2 * excess;
                (if excess > 0.0 { m } else { w }, w)
            }
            RdvVariant::Ratio2011 => {
                let r_dv = if e_v != 0.0 { e_d / e_v } else { 0.0 };
                (1.0 + p.kappa_c2 * (r_dv - p.kappa_c1).max(0.0), 1.0)
            }
        };
        // H_c = n_h / m.
        let n_h = match self.v.hc {
            HcVariant::Implementation => (self.h_c0 - self.h_c1) * w + self.h_c1 * m,
            HcVariant::Legacy2011 => self.h_c0 * w,
        };
        let x = -e_dv;
        let h_c = n_h / m;
        let linear = p.sigma_c0 + (x - self.eps_c0) * h_c;
        // σ_c1 = σ_c0 + (ε_c1 − ε_c0) H_c = den / m and H_c/σ_c1 = n_h / den.
        let den = p.sigma_c0 * m + (self.eps_c1 - self.eps_c0) * n_h;
        let k = n_h / den;
        let expo = den / m * elementary::exp((x - self.eps_c1) * k);
        if x <= self.eps_c0 {
            (p.sigma_c0, 0.0)
        } else if x <= self.eps_c1 {
            (linear, h_c)
        } else {
            (expo, k * expo)
        }
    }

    /// Frictional boundary σ_bs(σ_N) (MPa) and −dσ_bs/dσ_N (§6.4) for history maxima
    /// `(e_n_max, e_t_max)`, with the cohesive part σ_s softened by H_s when r_s > 0.
    #[inline(always)]
    fn friction_boundary(&self, s_n: f64, e_n_max: f64, e_t_max: f64) -> (f64, f64) {
        let p = &self.p;
        let s_s = if self.h_s > 0.0 {
            let emax = (e_n_max * e_n_max + p.alpha * e_t_max * e_t_max).sqrt();
            let bracket = emax / self.sqrt_alpha - self.sigma_s / self.e_t;
            let softened = self.sigma_s * elementary::exp(-self.h_s * bracket / self.sigma_s);
            if bracket > 0.0 {
                softened
            } else {
                self.sigma_s
            }
        } else {
            self.sigma_s
        };
        let dmu = p.mu_0 - p.mu_inf;
        let ex = elementary::exp(s_n * self.inv_sigma_n0);
        let sbs = s_s + dmu * p.sigma_n0 - p.mu_inf * s_n - dmu * p.sigma_n0 * ex;
        (sbs.max(0.0), p.mu_inf + dmu * ex)
    }

    /// Compression and friction branch (§6.3, §6.4) from `st` to `e` (e_N ≤ 0); the history
    /// maxima of `st` already include this step.
    fn compression(&self, ell: f64, st: &mut Ldpm2011State, e: [f64; 3], e_v: f64) {
        let x = CompressionIn {
            e,
            e_old: st.e,
            s_old: st.sigma,
            e_n_max: st.e_n_max,
            e_t_max: st.e_t_max,
        };
        let t = self.compression_trial(&x);
        let (s_n, cap) = if t.beyond {
            self.compression_cap(e[0], e_v, t.trial_n)
        } else {
            (t.trial_n.min(0.0), false)
        };
        let s_nf = self.friction_sigma_n(s_n, st.sigma[0]);
        let sbs = if self.needs_friction_boundary(t.tt, s_nf) {
            self.friction_boundary(s_nf, t.e_n_max, t.e_t_max).0
        } else {
            self.sigma_s
        };
        let (s_m, s_l, slip) = self.friction_return(&t, sbs);
        st.e_n_max = t.e_n_max;
        st.e_t_max = t.e_t_max;
        st.regime = Regime::Compression { cap, slip };
        self.commit(ell, st, e, [s_n, s_m, s_l], t.inv_enc);
    }

    /// First stage of the compression/friction branch (§6.3, §6.4), without branches: history
    /// maxima, the modulus E_Nc (E_d once σ_N,old ≤ −σ_c0), the normal trial σ_N,old + E_Nc Δe_N
    /// and whether it passes −σ_c0 (then the cap σ_bc ≥ σ_c0 must be evaluated), and the shear
    /// trial.
    #[inline(always)]
    pub(super) fn compression_trial(&self, x: &CompressionIn) -> CompressionTrial {
        let [en, em, el] = x.e;
        let et = (em * em + el * el).sqrt();
        let virgin = x.s_old[0] > -self.p.sigma_c0;
        let e_nc = if virgin { self.p.e0 } else { self.e_d };
        let (sno, eno) = if self.v.split_at_crossing {
            (x.s_old[0].min(0.0), x.e_old[0].min(0.0))
        } else {
            (x.s_old[0], x.e_old[0])
        };
        let trial_n = sno + e_nc * (en - eno);
        let tm = x.s_old[1] + self.e_t * (em - x.e_old[1]);
        let tl = x.s_old[2] + self.e_t * (el - x.e_old[2]);
        CompressionTrial {
            e_n_max: x.e_n_max.max(en),
            e_t_max: x.e_t_max.max(et),
            inv_enc: if virgin { self.inv_e0 } else { self.inv_ed },
            trial_n,
            beyond: trial_n < -self.p.sigma_c0,
            tm,
            tl,
            tt: (tm * tm + tl * tl).sqrt(),
        }
    }

    /// σ_N = max(trial, −σ_bc(e_N, e_V)) and whether it is on the cap, for a trial below −σ_c0
    /// (§6.3).
    #[inline(always)]
    pub(super) fn compression_cap(&self, en: f64, e_v: f64, trial_n: f64) -> (f64, bool) {
        let sbc = self.compressive_boundary(en, e_v).0;
        (trial_n.max(-sbc), trial_n < -sbc)
    }

    /// The σ_N the frictional boundary uses ([`FrictionSigmaN`]): the new or the committed one.
    #[inline(always)]
    pub(super) fn friction_sigma_n(&self, s_n: f64, s_n_old: f64) -> f64 {
        match self.v.friction_sigma_n {
            FrictionSigmaN::New => s_n,
            FrictionSigmaN::Old => s_n_old,
        }
    }

    /// Whether σ_bs must be evaluated: σ_bs ≥ σ_s for σ_N ≤ 0 without shear softening, so a
    /// shear trial |σ_T| ≤ σ_s sticks with σ_bs taken as σ_s (§6.4).
    #[inline(always)]
    pub(super) fn needs_friction_boundary(&self, tt: f64, s_nf: f64) -> bool {
        !((tt <= self.sigma_s) & (s_nf <= 0.0) & (self.h_s == 0.0))
    }

    /// Radial return of the shear trial onto σ_bs (MPa) (§6.4): (σ_M, σ_L, slipping).
    #[inline(always)]
    pub(super) fn friction_return(&self, t: &CompressionTrial, sbs: f64) -> (f64, f64, bool) {
        let slip = t.tt > sbs;
        let k = sbs / t.tt;
        if slip {
            (k * t.tm, k * t.tl, true)
        } else {
            (t.tm, t.tl, false)
        }
    }

    /// The continuous crossing of [`LawVariants::crossing_band`]: from a committed state `c` in
    /// the compression/friction regime to `s.e` with 0 < e_N < δ (δ = band·σ_t/E0), s = e_N/δ.
    /// With C the compression/friction branch from `c` at `(0, e_M, e_L)` (§6.3–6.4), T the
    /// tension branch from `c` at `e` (§6.2), s_c = max(e_N,c, 0)/δ and, for s ≥ s_c,
    /// w = (s − s_c)/(1 − s_c):
    ///
    /// - s ≥ s_c: σ_T = C_T + w (T_T − C_T), σ_N = N0 + w (T_N − N0), N0 = σ_N,c if s_c > 0 else C_N;
    /// - s < s_c: σ_T = C_T, σ_N = min(σ_N,c, 0) + (s/s_c) max(σ_N,c, 0).
    ///
    /// This is continuous in `e` for a fixed `c` (at e_N = 0 with the compression branch, at δ
    /// with the tension branch, at s_c), and reproduces `c` at `e = e_c` (idempotent). The
    /// history maxima and damage come from T; the state keeps the compression regime.
    fn crossing_blend(
        &self,
        info: &FacetInfo,
        committed: &Ldpm2011State,
        s: &FacetStrain,
    ) -> Ldpm2011State {
        let ell = info.length;
        let e = s.e;
        let delta = self.v.crossing_band * self.p.sigma_t * self.inv_e0;
        let c = self.update(
            info,
            committed,
            &FacetStrain {
                e: [0.0, e[1], e[2]],
                e_v: s.e_v,
            },
        );
        let mut t = *committed;
        let et = (e[1] * e[1] + e[2] * e[2]).sqrt();
        t.e_n_max = t.e_n_max.max(e[0]);
        t.e_t_max = t.e_t_max.max(et);
        self.tension(ell, &mut t, e);
        let x = e[0] / delta;
        let xc = (committed.e[0] / delta).clamp(0.0, 1.0);
        let sn_c = committed.sigma[0];
        let sig = if x >= xc {
            let w = (x - xc) / (1.0 - xc);
            let n0 = if xc > 0.0 { sn_c } else { c.sigma[0] };
            [
                n0 + w * (t.sigma[0] - n0),
                c.sigma[1] + w * (t.sigma[1] - c.sigma[1]),
                c.sigma[2] + w * (t.sigma[2] - c.sigma[2]),
            ]
        } else {
            [
                sn_c.min(0.0) + x / xc * sn_c.max(0.0),
                c.sigma[1],
                c.sigma[2],
            ]
        };
        let mut st = t;
        st.e = committed.e;
        st.sigma = committed.sigma;
        st.dissipated = committed.dissipated;
        self.commit(ell, &mut st, e, sig, self.inv_e0);
        st.regime = c.regime;
        st.e_v = s.e_v;
        st
    }

    /// Derivative of the tensile boundary σ_bt(e) for continued loading from the state `st`
    /// (history maxima `max(e_N,max, e_N)`, `max(e_T,max, e_T)`: a strain component at its
    /// maximum drags it along, one below it does not), by one-sided differences in the direction
    /// that increases each |e_j|; used by the tangent.
    fn boundary_gradient(&self, ell: f64, st: &Ldpm2011State) -> [f64; 3] {
        let a = self.p.alpha;
        let e = st.e;
        let (mn, mt) = (st.e_n_max, st.e_t_max);
        let f = |x: [f64; 3]| {
            let en = x[0].max(0.0);
            let et = (x[1] * x[1] + x[2] * x[2]).sqrt();
            let eps = (en * en + a * et * et).sqrt();
            if eps == 0.0 {
                return 0.0;
            }
            self.tensile_boundary(ell, en, et, mn.max(en), mt.max(et))
        };
        let eps = (e[0] * e[0] + a * (e[1] * e[1] + e[2] * e[2])).sqrt();
        let h = 1e-7 * eps;
        let f0 = f(e);
        let mut g = [0.0; 3];
        for j in 0..3 {
            let dir = if j > 0 && e[j] < 0.0 { -1.0 } else { 1.0 };
            let mut xp = e;
            xp[j] += dir * h;
            g[j] = (f(xp) - f0) / (dir * h);
        }
        g
    }
}

impl FacetLaw for Ldpm2011 {
    type State = Ldpm2011State;

    fn update(
        &self,
        info: &FacetInfo,
        committed: &Ldpm2011State,
        s: &FacetStrain,
    ) -> Ldpm2011State {
        let ell = info.length;
        let mut st = *committed;
        let e = s.e;
        if self.p.elastic_only {
            let sig = [self.p.e0 * e[0], self.e_t * e[1], self.e_t * e[2]];
            self.commit(ell, &mut st, e, sig, self.inv_e0);
            st.e_v = s.e_v;
            st.regime = Regime::Elastic;
            return st;
        }
        // Optional continuous compression → tension crossing (`LawVariants::crossing_band`).
        let blend = self.v.crossing_band > 0.0 && matches!(st.regime, Regime::Compression { .. });
        if blend && e[0] > 0.0 && e[0] < self.v.crossing_band * self.p.sigma_t * self.inv_e0 {
            return self.crossing_blend(info, committed, s);
        }
        // §6.5 rule 1: split at the tension → compression crossing.
        if self.v.split_at_crossing && st.e[0] > 0.0 && e[0] <= 0.0 && !blend {
            let lam = st.e[0] / (st.e[0] - e[0]);
            let mid = [
                0.0,
                st.e[1] + lam * (e[1] - st.e[1]),
                st.e[2] + lam * (e[2] - st.e[2]),
            ];
            let et_mid = (mid[1] * mid[1] + mid[2] * mid[2]).sqrt();
            st.e_t_max = st.e_t_max.max(et_mid);
            self.tension(ell, &mut st, mid);
        }
        let et = (e[1] * e[1] + e[2] * e[2]).sqrt();
        st.e_n_max = st.e_n_max.max(e[0]);
        st.e_t_max = st.e_t_max.max(et);
        if e[0] > 0.0 {
            self.tension(ell, &mut st, e);
        } else if !self.v.no_zero_strain_shortcut && e[0] == 0.0 && e[1] == 0.0 && e[2] == 0.0 {
            self.commit(ell, &mut st, e, [0.0; 3], self.inv_e0);
            st.regime = Regime::Elastic;
        } else {
            self.compression(ell, &mut st, e, s.e_v);
        }
        st.e_v = s.e_v;
        st
    }

    /// Batched update, bit-identical to [`FacetLaw::update`] per facet: blocks of 192 facets
    /// whose plain tension and plain compression facets run through the branch-free lane
    /// functions in vectorisable loops (see the `batch` module); the rest (crossings, the
    /// zero-strain shortcut, long facets, the elastic-only law, ε = 0, NaN) through `update`.
    fn update_many(
        &self,
        infos: &[FacetInfo],
        committed: &[Ldpm2011State],
        strains: &[FacetStrain],
        out: &mut [Ldpm2011State],
    ) {
        batch::update_many(self, infos, committed, strains, out);
    }

    /// [`FacetLaw::update_many`] written over the committed states (the same blocks).
    fn update_many_in_place(
        &self,
        infos: &[FacetInfo],
        strains: &[FacetStrain],
        states: &mut [Ldpm2011State],
    ) {
        batch::update_many_in_place(self, infos, strains, states);
    }

    #[inline]
    fn strain(state: &Ldpm2011State) -> Option<[f64; 3]> {
        Some(state.e)
    }

    #[inline]
    fn traction(state: &Ldpm2011State) -> Vec3 {
        Vec3::new(state.sigma[0], state.sigma[1], state.sigma[2])
    }

    /// Tangent ∂σ/∂e at fixed e_V (MPa):
    /// - tension, inside the boundary: the consistent tangent of σ = σ̂ g/ε, g = (e_N, αe_M, αe_L),
    ///   `E0 g gᵀ/ε² + σ̂ (D/ε − g gᵀ/ε³)`, D = diag(1, α, α) (= D E0 for a virgin facet);
    /// - tension, on the boundary: `(g/ε) ⊗ ∇σ_bt + σ̂ (D/ε − g gᵀ/ε³)`, ∇σ_bt of the loading
    ///   boundary (history maxima following the strain) by central differences;
    /// - tension, open: zero;
    /// - compression: normal entry E0 or E_d (by the current σ_N) inside the cap, and on the cap
    ///   the slope dσ_bc/dx of the boundary along a path of constant e_D (0 on the flat part);
    ///   shear: αE0·I when sticking, αE0 (I − t tᵀ) when slipping (t = σ_T direction), plus the
    ///   coupling ∂σ_T/∂e_N = (dσ_bs/dσ_N)·K_NN t for the default friction variant (the slope for
    ///   continued slip; an increment towards more compression enlarges σ_bs and sticks).
    fn tangent(&self, info: &FacetInfo, st: &Ldpm2011State) -> Mat3 {
        let a = self.p.alpha;
        let e0 = self.p.e0;
        let elastic = Mat3::from_diagonal(&Vec3::new(e0, self.e_t, self.e_t));
        match st.regime {
            Regime::Elastic => elastic,
            Regime::TensionOpen => Mat3::zeros(),
            Regime::TensionElastic | Regime::TensionBoundary => {
                let [en, em, el] = st.e;
                let eps = (en * en + a * (em * em + el * el)).sqrt();
                if eps == 0.0 {
                    return elastic;
                }
                let g = Vec3::new(en, a * em, a * el);
                let s = st.sigma;
                let sg = (s[0] * s[0] + (s[1] * s[1] + s[2] * s[2]) / a).sqrt();
                let d = Mat3::from_diagonal(&Vec3::new(1.0, a, a));
                let geo = (d / eps - g * g.transpose() / (eps * eps * eps)) * sg;
                let dsig = if st.regime == Regime::TensionElastic {
                    g * (e0 / eps)
                } else {
                    let gr = self.boundary_gradient(info.length, st);
                    Vec3::new(gr[0], gr[1], gr[2])
                };
                g / eps * dsig.transpose() + geo
            }
            Regime::Compression { cap, slip } => {
                let k_nn = if cap {
                    self.compressive_boundary(st.e[0], st.e_v).1
                } else if st.sigma[0] > -self.p.sigma_c0 {
                    e0
                } else {
                    self.e_d
                };
                let mut k = Mat3::zeros();
                k[(0, 0)] = k_nn;
                let st_mag = st.sigma[1].hypot(st.sigma[2]);
                if slip && st_mag > 0.0 {
                    let t = [st.sigma[1] / st_mag, st.sigma[2] / st_mag];
                    for i in 0..2 {
                        for j in 0..2 {
                            let id = if i == j { 1.0 } else { 0.0 };
                            k[(i + 1, j + 1)] = self.e_t * (id - t[i] * t[j]);
                        }
                    }
                    if self.v.friction_sigma_n == FrictionSigmaN::New {
                        let (_, mu) = self.friction_boundary(st.sigma[0], st.e_n_max, st.e_t_max);
                        k[(1, 0)] = -mu * k_nn * t[0];
                        k[(2, 0)] = -mu * k_nn * t[1];
                    }
                } else {
                    k[(1, 1)] = self.e_t;
                    k[(2, 2)] = self.e_t;
                }
                k
            }
        }
    }

    fn elastic_moduli(&self) -> (f64, f64) {
        (self.p.e0, self.e_t)
    }

    fn max_normal_modulus(&self) -> f64 {
        self.p.e0.max(self.e_d)
    }

    fn fields() -> &'static [&'static str] {
        &["crack_opening", "damage", "dissipated_energy"]
    }

    /// `crack_opening` (mm, w = ℓ |e − σ/E| of §5.3 with E = (E0, αE0, αE0), from the state's
    /// strain and traction), `damage`, `dissipated_energy` (N/mm).
    fn field_values(&self, info: &FacetInfo, state: &Ldpm2011State, out: &mut [f64]) {
        let v = [
            self.crack_opening(info.length, state.e, state.sigma),
            state.damage,
            state.dissipated,
        ];
        for (o, x) in out.iter_mut().zip(v) {
            *o = x;
        }
    }

    fn dissipated_energy(state: &Ldpm2011State) -> f64 {
        state.dissipated
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info(ell: f64) -> FacetInfo {
        FacetInfo {
            length: ell,
            area: 1.0,
        }
    }

    #[test]
    fn constructor_validates() {
        let p = Ldpm2011Params {
            mu_0: -1.0,
            ..Ldpm2011Params::default()
        };
        let e = Ldpm2011::new(p).unwrap_err().to_string();
        assert!(e.contains("mu_0"), "{e}");
        let v = LawVariants {
            guard_chi: 1.5,
            ..LawVariants::default()
        };
        assert!(Ldpm2011::with_variants(Ldpm2011Params::default(), v).is_err());
    }

    #[test]
    fn virgin_elastic_tangent_matches_finite_difference() {
        let law = Ldpm2011::new(Ldpm2011Params::default()).unwrap();
        let e = [2e-5, 1e-5, -1.5e-5];
        for regime_strain in [e, [2e-4, 1e-4, -1.5e-4]] {
            let st = law.update(
                &info(10.0),
                &Ldpm2011State::default(),
                &FacetStrain {
                    e: regime_strain,
                    e_v: 0.0,
                },
            );
            let k = law.tangent(&info(10.0), &st);
            // forward finite difference of the update from the state (continued loading).
            let h = 1e-9;
            for j in 0..3 {
                let mut x = regime_strain;
                x[j] += h * regime_strain[j].signum();
                let s2 = law.update(&info(10.0), &st, &FacetStrain { e: x, e_v: 0.0 });
                for i in 0..3 {
                    let fd = (s2.sigma[i] - st.sigma[i]) / (h * regime_strain[j].signum());
                    let scale = k.abs().max();
                    assert!(
                        (fd - k[(i, j)]).abs() < 1e-3 * scale,
                        "{i}{j}: fd {fd} vs {}",
                        k[(i, j)]
                    );
                }
            }
        }
    }

    #[test]
    fn compression_tangent_matches_finite_difference() {
        // Sticking (elastic) and slipping states at fixed e_V; continuation differences from the
        // state itself in the loading direction.
        let law = Ldpm2011::new(Ldpm2011Params::default()).unwrap();
        for e in [[-1e-3, 2e-4, -1e-4], [-1e-3, 2e-3, 1e-3]] {
            let e_v = -1e-3;
            let st = law.update(
                &info(10.0),
                &Ldpm2011State::default(),
                &FacetStrain { e, e_v },
            );
            let k = law.tangent(&info(10.0), &st);
            let h = 1e-9;
            for j in 0..3 {
                // shear: further loading; normal: towards e_N = 0, where σ_bs shrinks and the
                // facet keeps slipping (in the other direction it sticks, see the tangent doc).
                let dir = if j > 0 && e[j] < 0.0 { -1.0 } else { 1.0 };
                let mut x = e;
                x[j] += dir * h;
                let s2 = law.update(&info(10.0), &st, &FacetStrain { e: x, e_v });
                for i in 0..3 {
                    let fd = (s2.sigma[i] - st.sigma[i]) / (dir * h);
                    assert!(
                        (fd - k[(i, j)]).abs() < 1e-4 * law.p.e0,
                        "{e:?} {i}{j}: fd {fd} vs {}",
                        k[(i, j)]
                    );
                }
            }
        }
    }
    #[test]
    fn crossing_band_makes_the_compression_to_tension_crossing_continuous() {
        // A facet compressed, then sheared in y until it slips, then sheared back in x and
        // relieved to e_N ≈ 0⁻: σ_T (slip direction) is not parallel to e_T (total strain).
        let p = Ldpm2011Params::benchmark_2026();
        let path = [
            [-1e-4, 0.0, 0.0],
            [-1e-4, 0.0, 4e-3],
            [-1e-4, 1e-3, 4e-3],
            [-1e-9, 1e-3, 4e-3],
        ];
        let run = |law: &Ldpm2011| {
            let mut st = Ldpm2011State::default();
            for e in path {
                st = law.update(&info(10.0), &st, &FacetStrain { e, e_v: -3e-5 });
            }
            st
        };
        let at = |law: &Ldpm2011, st: &Ldpm2011State, en: f64| {
            let e = [en, 1e-3, 4e-3];
            law.update(&info(10.0), st, &FacetStrain { e, e_v: -3e-5 })
        };
        let dist = |a: &Ldpm2011State, b: &Ldpm2011State| {
            (0..3)
                .map(|i| (a.sigma[i] - b.sigma[i]).abs())
                .fold(0.0, f64::max)
        };
        let spec = Ldpm2011::new(p).unwrap();
        let c = run(&spec);
        assert!(matches!(c.regime, Regime::Compression { slip: true, .. }));
        // The spec's update jumps at e_N = 0 (σ_T turns to the total-strain direction).
        let jump = dist(&at(&spec, &c, -1e-13), &at(&spec, &c, 1e-13));
        assert!(jump > 0.1, "{jump}");
        let band = 0.1;
        let law = Ldpm2011::with_variants(
            p,
            LawVariants {
                crossing_band: band,
                ..LawVariants::default()
            },
        )
        .unwrap();
        let c = run(&law);
        let delta = band * p.sigma_t / p.e0;
        // Continuous at 0 (compression side), at δ (tension branch) and inside the band.
        for x in [0.0, delta, 0.37 * delta] {
            let d = dist(&at(&law, &c, x - 1e-13), &at(&law, &c, x + 1e-13));
            assert!(d < 1e-6, "x = {x}: {d}");
        }
        // Outside the band the tension branch of the spec is unchanged.
        assert_eq!(
            at(&law, &c, 2.0 * delta).sigma,
            at(&spec, &c, 2.0 * delta).sigma
        );
        // A committed state inside the band: idempotent, and continuous around its own strain,
        // at 0 and at δ.
        let b = at(&law, &c, 0.4 * delta);
        assert!(dist(&at(&law, &b, 0.4 * delta), &b) < 1e-12);
        for x in [0.0, 0.4 * delta, delta] {
            let d = dist(&at(&law, &b, x - 1e-13), &at(&law, &b, x + 1e-13));
            assert!(d < 1e-6, "from the band state, x = {x}: {d}");
        }
        // The end of the band is the tension branch from the band state.
        let mut t = b;
        let e = [delta, 1e-3, 4e-3];
        let et = (e[1] * e[1] + e[2] * e[2]).sqrt();
        t.e_n_max = t.e_n_max.max(e[0]);
        t.e_t_max = t.e_t_max.max(et);
        law.tension(10.0, &mut t, e);
        assert!(dist(&at(&law, &b, delta * (1.0 - 1e-12)), &t) < 1e-6);
    }
}
