//! Parameters and variants of the LDPM 2011 law (formulation §6.6, §6.7, §8).
//!
//! [`Ldpm2011Params`] holds the material constants with named fields (units in each field's doc),
//! [`LawVariants`] the implementation choices of §6.7 (defaults = the spec defaults).
//! Parameter sets can be built from presets ([`Ldpm2011Params::preset`]), read from our own serde
//! JSON, or imported from the jax-ldpm / Abaqus key set ([`Ldpm2011Params::from_jax_json`]).

use crate::error::{check_non_negative, check_positive, check_range, Error, Result};

/// Material parameters of the LDPM 2011 facet law (formulation §6.6).
///
/// Stresses and moduli in MPa, lengths in mm, density in t/mm³; ratios are dimensionless.
/// Build with a preset (e.g. [`Ldpm2011Params::cusatis2011_sec3`]) and change fields, then check
/// with [`Ldpm2011Params::validate`] (the law constructor does it too).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ldpm2011Params {
    /// Mass density ρ, t/mm³ (≈ 2.4e-9 for concrete).
    pub rho: f64,
    /// Normal elastic modulus of the facets E0 (= E_N), MPa.
    pub e0: f64,
    /// Shear-normal coupling α = E_T/E0, dimensionless, in (0, 1].
    pub alpha: f64,
    /// Tensile strength σ_t, MPa.
    pub sigma_t: f64,
    /// Tensile characteristic length l_t = 2 E0 G_t / σ_t², mm.
    pub l_t: f64,
    /// Shear-to-tensile strength ratio r_st = σ_s/σ_t, dimensionless.
    pub r_st: f64,
    /// Softening exponent n_t of H0(ω) = H_t (2ω/π)^n_t, dimensionless, ≥ 0.
    pub n_t: f64,
    /// Tensile unloading parameter k_t ∈ [0, 1] (§6.2), dimensionless.
    pub k_t: f64,
    /// Yield (pore-collapse) stress in compression σ_c0, MPa (a positive magnitude).
    pub sigma_c0: f64,
    /// Initial hardening modulus ratio H_c0/E0, dimensionless.
    pub h_c0_ratio: f64,
    /// Final hardening modulus ratio H_c1/E0, dimensionless (implementation form of H_c, §6.7).
    pub h_c1_ratio: f64,
    /// Transitional strain ratio κ_c0 = ε_c1/ε_c0, dimensionless, ≥ 1.
    pub kappa_c0: f64,
    /// Deviatoric-volumetric threshold κ_c1 of H_c(r_DV), dimensionless.
    pub kappa_c1: f64,
    /// Deviatoric damage parameter κ_c2 of H_c(r_DV), dimensionless.
    pub kappa_c2: f64,
    /// Volumetric threshold ratio κ_c3 = ε_V0/ε_c0, dimensionless (0.1 in all reference codes).
    pub kappa_c3: f64,
    /// Deviatoric coupling β in e_DV = e_V + β e_D, dimensionless, in [0, 1].
    pub beta: f64,
    /// Densified unloading modulus ratio E_d/E0, dimensionless.
    pub e_d_ratio: f64,
    /// Initial internal friction coefficient μ0, dimensionless.
    pub mu_0: f64,
    /// Asymptotic internal friction coefficient μ∞, dimensionless.
    pub mu_inf: f64,
    /// Transitional normal stress σ_N0 of the friction law, MPa (positive).
    pub sigma_n0: f64,
    /// Shear softening modulus ratio r_s = H_s/E0 ("Hr" in jax-ldpm), dimensionless; 0 = off.
    pub r_s: f64,
    /// Purely elastic facets (jax-ldpm "EAF" = 1): σ_N = E0 e_N, σ_T = αE0 e_T, nothing else.
    pub elastic_only: bool,
}

impl Ldpm2011Params {
    /// Tensile fracture energy G_t = l_t σ_t² / (2 E0), N/mm.
    pub fn g_t(&self) -> f64 {
        self.l_t * self.sigma_t * self.sigma_t / (2.0 * self.e0)
    }

    /// Shear strength σ_s = r_st σ_t, MPa.
    pub fn sigma_s(&self) -> f64 {
        self.r_st * self.sigma_t
    }

    /// Compressive yield strain ε_c0 = σ_c0 / E0.
    pub fn eps_c0(&self) -> f64 {
        self.sigma_c0 / self.e0
    }

    /// Tensile softening modulus H_t(ℓ) = 2E0/(l_t/ℓ − 1), MPa, for an edge of length `ell` mm
    /// (formulation §6.2, no long-facet guard).
    pub fn h_t(&self, ell: f64) -> f64 {
        2.0 * self.e0 / (self.l_t / ell - 1.0)
    }

    /// Part II (Cusatis et al. 2011) "Section 3" set (formulation §8.1).
    pub fn cusatis2011_sec3() -> Self {
        Self {
            rho: 2.37e-9,
            e0: 43748.0,
            alpha: 0.25,
            sigma_t: 4.03,
            l_t: 120.0,
            r_st: 2.7,
            n_t: 0.2,
            k_t: 0.0,
            sigma_c0: 150.0,
            h_c0_ratio: 0.4,
            h_c1_ratio: 0.1,
            kappa_c0: 2.0,
            kappa_c1: 1.0,
            kappa_c2: 5.0,
            kappa_c3: 0.1,
            beta: 0.0,
            e_d_ratio: 1.0,
            mu_0: 0.2,
            mu_inf: 0.0,
            sigma_n0: 600.0,
            r_s: 0.0,
            elastic_only: false,
        }
    }

    /// Part II (Cusatis et al. 2011) "Section 4" set (formulation §8.1).
    pub fn cusatis2011_sec4() -> Self {
        Self {
            rho: 2.40e-9,
            e0: 46260.0,
            sigma_t: 3.04,
            l_t: 100.0,
            r_st: 5.75,
            sigma_c0: 35.0,
            h_c0_ratio: 0.1,
            kappa_c0: 4.0,
            mu_0: 0.05,
            ..Self::cusatis2011_sec3()
        }
    }

    /// Part II (Cusatis et al. 2011) "Section 5.1" set (formulation §8.1).
    pub fn cusatis2011_sec5_1() -> Self {
        Self {
            rho: 2.29e-9,
            e0: 38636.0,
            sigma_t: 4.16,
            l_t: 100.0,
            r_st: 2.7,
            sigma_c0: 120.0,
            h_c0_ratio: 0.67,
            kappa_c0: 3.8,
            kappa_c1: 1.2,
            mu_0: 0.4,
            e_d_ratio: 1.81,
            ..Self::cusatis2011_sec3()
        }
    }

    /// The jax-ldpm benchmark set (dog-bone, bending, compression; 2026 implementation
    /// comparison), formulation §8.2 and `tests/data/params/benchmark2026.jax.json`.
    pub fn benchmark_2026() -> Self {
        Self {
            rho: 2.338e-9,
            e0: 60273.0,
            alpha: 0.25,
            sigma_t: 3.44,
            l_t: 500.0,
            r_st: 2.6,
            n_t: 0.4,
            k_t: 0.0,
            sigma_c0: 150.0,
            h_c0_ratio: 0.4,
            h_c1_ratio: 0.1,
            kappa_c0: 4.0,
            kappa_c1: 1.0,
            kappa_c2: 5.0,
            kappa_c3: 0.1,
            beta: 0.0,
            e_d_ratio: 1.0,
            mu_0: 0.4,
            mu_inf: 0.0,
            sigma_n0: 600.0,
            r_s: 0.0,
            elastic_only: false,
        }
    }

    /// The single-tetrahedron study set, formulation §8.2 and
    /// `tests/data/params/single_tet.jax.json` (μ∞ = 0, E_d/E0 = 1, β = 0, k_t = 0, H_c1/E0 = 0.1
    /// as in that file).
    pub fn single_tet() -> Self {
        Self {
            rho: 2.4e-9,
            e0: 3.0e4,
            alpha: 0.2,
            sigma_t: 3.0,
            l_t: 250.0,
            r_st: 2.5,
            n_t: 0.2,
            k_t: 0.0,
            sigma_c0: 120.0,
            h_c0_ratio: 0.33,
            h_c1_ratio: 0.1,
            kappa_c0: 3.0,
            kappa_c1: 0.5,
            kappa_c2: 5.0,
            kappa_c3: 0.1,
            beta: 0.0,
            e_d_ratio: 1.0,
            mu_0: 0.4,
            mu_inf: 0.0,
            sigma_n0: 600.0,
            r_s: 0.0,
            elastic_only: false,
        }
    }

    /// Names accepted by [`Ldpm2011Params::preset`].
    pub const PRESETS: [&'static str; 5] = [
        "benchmark-2026",
        "cusatis2011-sec3",
        "cusatis2011-sec4",
        "cusatis2011-sec5.1",
        "single-tet",
    ];

    /// A preset by name: one of [`Ldpm2011Params::PRESETS`].
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "benchmark-2026" => Ok(Self::benchmark_2026()),
            "cusatis2011-sec3" => Ok(Self::cusatis2011_sec3()),
            "cusatis2011-sec4" => Ok(Self::cusatis2011_sec4()),
            "cusatis2011-sec5.1" => Ok(Self::cusatis2011_sec5_1()),
            "single-tet" => Ok(Self::single_tet()),
            _ => Err(Error::param(
                "preset",
                name,
                &format!("unknown preset; known: {}", Self::PRESETS.join(", ")),
            )),
        }
    }

    /// Names of the scalar parameters accepted by [`Ldpm2011Params::set`] (the field names;
    /// `elastic_only` takes 0 or 1).
    pub const NAMES: [&'static str; 22] = [
        "rho",
        "e0",
        "alpha",
        "sigma_t",
        "l_t",
        "r_st",
        "n_t",
        "k_t",
        "sigma_c0",
        "h_c0_ratio",
        "h_c1_ratio",
        "kappa_c0",
        "kappa_c1",
        "kappa_c2",
        "kappa_c3",
        "beta",
        "e_d_ratio",
        "mu_0",
        "mu_inf",
        "sigma_n0",
        "r_s",
        "elastic_only",
    ];

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "rho" => &mut self.rho,
            "e0" => &mut self.e0,
            "alpha" => &mut self.alpha,
            "sigma_t" => &mut self.sigma_t,
            "l_t" => &mut self.l_t,
            "r_st" => &mut self.r_st,
            "n_t" => &mut self.n_t,
            "k_t" => &mut self.k_t,
            "sigma_c0" => &mut self.sigma_c0,
            "h_c0_ratio" => &mut self.h_c0_ratio,
            "h_c1_ratio" => &mut self.h_c1_ratio,
            "kappa_c0" => &mut self.kappa_c0,
            "kappa_c1" => &mut self.kappa_c1,
            "kappa_c2" => &mut self.kappa_c2,
            "kappa_c3" => &mut self.kappa_c3,
            "beta" => &mut self.beta,
            "e_d_ratio" => &mut self.e_d_ratio,
            "mu_0" => &mut self.mu_0,
            "mu_inf" => &mut self.mu_inf,
            "sigma_n0" => &mut self.sigma_n0,
            "r_s" => &mut self.r_s,
            _ => return None,
        })
    }

    /// Overrides one parameter by its field name (see [`Ldpm2011Params::NAMES`]), e.g. from a
    /// case file. The value is checked by the same rule as [`Ldpm2011Params::validate`]; on error
    /// `self` is unchanged.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let mut trial = *self;
        if name == "elastic_only" {
            trial.elastic_only = if value == 0.0 {
                false
            } else if value == 1.0 {
                true
            } else {
                return Err(Error::param(name, value, "must be 0 or 1"));
            };
        } else {
            match trial.slot(name) {
                Some(s) => *s = value,
                None => {
                    return Err(Error::param(
                        name,
                        value,
                        &format!("unknown parameter; known: {}", Self::NAMES.join(", ")),
                    ))
                }
            }
        }
        trial.validate()?;
        *self = trial;
        Ok(())
    }

    /// Checks every parameter; the error names the first offending field and its value.
    pub fn validate(&self) -> Result<()> {
        check_positive("rho", self.rho)?;
        check_positive("e0", self.e0)?;
        if !(self.alpha.is_finite() && self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(Error::param("alpha", self.alpha, "must be in (0, 1]"));
        }
        check_positive("sigma_t", self.sigma_t)?;
        check_positive("l_t", self.l_t)?;
        check_positive("r_st", self.r_st)?;
        check_non_negative("n_t", self.n_t)?;
        check_range("k_t", self.k_t, 0.0, 1.0)?;
        check_positive("sigma_c0", self.sigma_c0)?;
        check_non_negative("h_c0_ratio", self.h_c0_ratio)?;
        check_non_negative("h_c1_ratio", self.h_c1_ratio)?;
        if !(self.kappa_c0.is_finite() && self.kappa_c0 >= 1.0) {
            return Err(Error::param(
                "kappa_c0",
                self.kappa_c0,
                "must be finite and >= 1 (eps_c1 >= eps_c0)",
            ));
        }
        check_non_negative("kappa_c1", self.kappa_c1)?;
        check_non_negative("kappa_c2", self.kappa_c2)?;
        check_positive("kappa_c3", self.kappa_c3)?;
        check_range("beta", self.beta, 0.0, 1.0)?;
        check_positive("e_d_ratio", self.e_d_ratio)?;
        check_non_negative("mu_0", self.mu_0)?;
        check_non_negative("mu_inf", self.mu_inf)?;
        check_positive("sigma_n0", self.sigma_n0)?;
        check_non_negative("r_s", self.r_s)?;
        Ok(())
    }

    /// Imports a parameter file in the jax-ldpm / Abaqus key set (formulation §8.2 and the key
    /// map of the shared README): `rho, E0, alpha, ft, chLen, fr, sen_c, fc, RinHardMod, tsrn_e,
    /// dk1, dk2, dk3 (= H_c1/E0), fmu_0, fmu_inf, sf0, DensRatio, beta, unkt, Hr, EAF`.
    ///
    /// Keys not of the law (`damping_v`, `damping_w`) and the unused unloading parameters
    /// `unks`, `unkc` are accepted only if 0 (they have no counterpart in this law); any other key
    /// is an error. Missing law keys are an error naming the key. κ_c3 is fixed at 0.1.
    pub fn from_jax_json(text: &str) -> Result<Self> {
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| Error::Invalid(format!("jax parameter JSON: {e}")))?;
        let obj = v
            .as_object()
            .ok_or_else(|| Error::Invalid("jax parameter JSON: expected an object".into()))?;
        const MAP: [(&str, &str); 21] = [
            ("rho", "rho"),
            ("E0", "e0"),
            ("alpha", "alpha"),
            ("ft", "sigma_t"),
            ("chLen", "l_t"),
            ("fr", "r_st"),
            ("sen_c", "n_t"),
            ("fc", "sigma_c0"),
            ("RinHardMod", "h_c0_ratio"),
            ("tsrn_e", "kappa_c0"),
            ("dk1", "kappa_c1"),
            ("dk2", "kappa_c2"),
            ("dk3", "h_c1_ratio"),
            ("fmu_0", "mu_0"),
            ("fmu_inf", "mu_inf"),
            ("sf0", "sigma_n0"),
            ("DensRatio", "e_d_ratio"),
            ("beta", "beta"),
            ("unkt", "k_t"),
            ("Hr", "r_s"),
            ("EAF", "elastic_only"),
        ];
        const IGNORED_IF_ZERO: [&str; 4] = ["damping_v", "damping_w", "unks", "unkc"];
        let num = |key: &str, val: &serde_json::Value| -> Result<f64> {
            val.as_f64()
                .ok_or_else(|| Error::param(key, val, "must be a number"))
        };
        for (key, val) in obj {
            if IGNORED_IF_ZERO.contains(&key.as_str()) {
                let x = num(key, val)?;
                if x != 0.0 {
                    return Err(Error::param(
                        key,
                        x,
                        "not a facet-law parameter here; only 0 is accepted",
                    ));
                }
            } else if !MAP.iter().any(|(k, _)| k == key) {
                return Err(Error::param(key, val, "unknown jax-ldpm parameter key"));
            }
        }
        let mut p = Self::cusatis2011_sec3();
        for (jkey, ours) in MAP {
            let val = obj
                .get(jkey)
                .ok_or_else(|| Error::param(jkey, "(missing)", "required jax-ldpm key"))?;
            let x = num(jkey, val)?;
            if ours == "elastic_only" {
                p.elastic_only = if x == 0.0 {
                    false
                } else if x == 1.0 {
                    true
                } else {
                    return Err(Error::param(jkey, x, "must be 0 or 1"));
                };
            } else if let Some(s) = p.slot(ours) {
                *s = x;
            }
        }
        p.kappa_c3 = 0.1;
        p.validate()?;
        Ok(p)
    }

    /// Parses our own serde JSON (the field names of this struct, all required), validated.
    pub fn from_json(text: &str) -> Result<Self> {
        let p: Self = serde_json::from_str(text)
            .map_err(|e| Error::Invalid(format!("parameter JSON: {e}")))?;
        p.validate()?;
        Ok(p)
    }

    /// Parses either our own JSON or the jax-ldpm key set (recognised by its `E0` key).
    pub fn from_json_any(text: &str) -> Result<Self> {
        let v: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| Error::Invalid(format!("parameter JSON: {e}")))?;
        if v.get("E0").is_some() {
            Self::from_jax_json(text)
        } else {
            Self::from_json(text)
        }
    }
}

impl Default for Ldpm2011Params {
    /// The Part II (Cusatis et al. 2011) Section 3 set.
    fn default() -> Self {
        Self::cusatis2011_sec3()
    }
}

/// Form of the compressive hardening modulus H_c(r_DV) (formulation §6.3, §6.7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum HcVariant {
    /// `H_c = (H_c0 − H_c1)/(1 + κ_c2⟨r_DV − κ_c1⟩) + H_c1` (Chrono, jax-ldpm; default).
    #[default]
    Implementation,
    /// `H_c = H_c0/(1 + κ_c2⟨r_DV − κ_c1⟩)` (presumed 2011 paper form; H_c1 unused).
    Legacy2011,
}

/// Definition of the volumetric-deviatoric ratio r_DV (formulation §6.3, §6.7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum RdvVariant {
    /// `r_DV = −|e_D|/(e_V − ε_V0)` for e_V ≤ 0, `|e_D|/ε_V0` for e_V > 0 (default).
    #[default]
    Implementation,
    /// `r_DV = e_D/e_V` (presumed 2011 form; 0 when e_V = 0).
    Ratio2011,
}

/// Which normal stress enters the frictional boundary σ_bs (formulation §6.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FrictionSigmaN {
    /// The new σ_N of the same step (jax-ldpm / Abaqus; default).
    #[default]
    New,
    /// The committed σ_N of the previous step (Chrono parity).
    Old,
}

/// Implementation choices of the LDPM 2011 law (formulation §6.5, §6.7); `Default` gives the spec
/// defaults. (The facet normal and area choice belongs to the geometry, see
/// [`crate::geometry::facet::FacetNormal`].)
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LawVariants {
    /// Form of H_c.
    pub hc: HcVariant,
    /// Form of r_DV.
    pub rdv: RdvVariant,
    /// σ_N used in the frictional boundary.
    pub friction_sigma_n: FrictionSigmaN,
    /// Long-facet guard for ℓ ≥ χ l_t (§6.2): reduce σ_t and cap H_t (default on).
    pub long_facet_guard: bool,
    /// χ of the long-facet guard, in (0, 1) (default 0.99).
    pub guard_chi: f64,
    /// §6.5 rule 1: split a step that crosses from tension into compression at e_N = 0
    /// (default on). Off = the literal explicit-code update.
    pub split_at_crossing: bool,
    /// §6.5 rule 2: no "ε = 0 ⇒ σ = 0" shortcut; e_N ≤ 0 always takes the compression/friction
    /// branch (default on).
    pub no_zero_strain_shortcut: bool,
    /// Continuous compression → tension crossing (an addition, not in the spec; default 0 =
    /// off, the spec's literal §6.5 update). When > 0, a facet whose committed state is in the
    /// compression/friction branch and whose new e_N lies in `(0, δ)`, δ = `crossing_band`·σ_t/E0,
    /// takes σ_N from the tension branch and blends the shear traction linearly in e_N between
    /// the compression/friction value at e_N = 0 and the tension-branch value at δ. Without it the
    /// shear traction of a slipping facet jumps at e_N = 0 (it turns from the slip direction to
    /// the total-strain direction of §6.2), which stalls Newton iterations. Dimensionless, ≥ 0.
    pub crossing_band: f64,
}

impl Default for LawVariants {
    fn default() -> Self {
        Self {
            hc: HcVariant::Implementation,
            rdv: RdvVariant::Implementation,
            friction_sigma_n: FrictionSigmaN::New,
            long_facet_guard: true,
            guard_chi: 0.99,
            split_at_crossing: true,
            no_zero_strain_shortcut: true,
            crossing_band: 0.0,
        }
    }
}

impl LawVariants {
    /// The presumed 2011-paper forms of H_c and r_DV, other choices at their defaults.
    pub fn legacy_2011() -> Self {
        Self {
            hc: HcVariant::Legacy2011,
            rdv: RdvVariant::Ratio2011,
            ..Self::default()
        }
    }

    /// Checks the numeric options.
    pub fn validate(&self) -> Result<()> {
        if !(self.guard_chi.is_finite() && self.guard_chi > 0.0 && self.guard_chi < 1.0) {
            return Err(Error::param(
                "guard_chi",
                self.guard_chi,
                "must be in (0, 1)",
            ));
        }
        if !(self.crossing_band.is_finite() && self.crossing_band >= 0.0) {
            return Err(Error::param(
                "crossing_band",
                self.crossing_band,
                "must be finite and ≥ 0",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_validate() {
        for name in Ldpm2011Params::PRESETS {
            Ldpm2011Params::preset(name).unwrap().validate().unwrap();
        }
        assert!(Ldpm2011Params::preset("nope").is_err());
    }

    #[test]
    fn sec3_derived_values() {
        // §8.1 derived values: G_t = 0.02227 N/mm, σ_s = 10.88 MPa, ε_c0 = 3.429e-3.
        let p = Ldpm2011Params::cusatis2011_sec3();
        assert!((p.g_t() - 0.0222743).abs() < 1e-7);
        assert!((p.sigma_s() - 10.881).abs() < 1e-9);
        assert!((p.eps_c0() - 3.4287e-3).abs() < 1e-7);
        // §9.3: H_t(10) = 7954.18.
        assert!((p.h_t(10.0) - 7954.18).abs() < 0.01);
    }

    #[test]
    fn set_checks_name_and_value() {
        let mut p = Ldpm2011Params::default();
        p.set("sigma_t", 3.5).unwrap();
        assert_eq!(p.sigma_t, 3.5);
        let e = p.set("sigma_t", -1.0).unwrap_err().to_string();
        assert!(e.contains("sigma_t") && e.contains("-1"), "{e}");
        assert_eq!(p.sigma_t, 3.5);
        assert!(p
            .set("bogus", 1.0)
            .unwrap_err()
            .to_string()
            .contains("bogus"));
        p.set("elastic_only", 1.0).unwrap();
        assert!(p.elastic_only);
    }

    #[test]
    fn serde_round_trip() {
        let p = Ldpm2011Params::cusatis2011_sec5_1();
        let s = serde_json::to_string(&p).unwrap();
        assert_eq!(Ldpm2011Params::from_json_any(&s).unwrap(), p);
        let v = LawVariants::default();
        let s = serde_json::to_string(&v).unwrap();
        assert_eq!(serde_json::from_str::<LawVariants>(&s).unwrap(), v);
        assert_eq!(serde_json::from_str::<LawVariants>("{}").unwrap(), v);
    }
}
