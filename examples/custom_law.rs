//! A facet law written outside the crate, run through the same machinery as the built-in laws.
//!
//! The law here is a scalar isotropic damage law with exponential softening on an effective
//! strain (a textbook model, not part of the LDPM formulation):
//!
//! - effective strain `ε = sqrt(⟨e_N⟩₊² + α (e_M² + e_L²))`, `α = E_T / E_N`, and its history
//!   maximum `κ = max ε`;
//! - damage `ω(κ) = 1 − (ε₀/κ) exp(−(κ − ε₀)/ε_s)` for `κ > ε₀ = σ_t / E_N` (0 before), so that
//!   the effective stress `(1 − ω) E_N κ = σ_t exp(−(κ − ε₀)/ε_s)` softens exponentially;
//! - tractions `σ_N = (1 − ω) E_N e_N` in tension and `E_N e_N` in compression (cracks close),
//!   `σ_{M,L} = (1 − ω) E_T e_{M,L}`;
//! - the softening strain is regularised by the facet length ℓ (crack band): the energy per unit
//!   facet area of a full separation, `ℓ σ_t (ε₀/2 + ε_s)`, equals the fracture energy `G_t`,
//!   i.e. `ε_s = G_t/(ℓ σ_t) − ε₀/2`; facets too long for that (`ℓ ≥ 2 E_N G_t / σ_t²`) get a
//!   small positive `ε_s` (their energy is then slightly above `G_t`);
//! - dissipated energy per unit area `D(κ) = ℓ [W(κ) − σ(κ) κ / 2]`, `W` the work along the
//!   envelope: `D = ℓ σ_t [ε₀/2 + ε_s (1 − x) − κ x / 2]` with `x = exp(−(κ − ε₀)/ε_s)`.
//!
//! The example generates a small prism of the 2026 benchmark concrete, builds the model with
//! `ldpm::lab::axial::model_from_mesostructure`, runs a direct tension test between grips with the
//! explicit solver (`ldpm::lab::axial::run_axial`), prints the peak stress and writes
//! `curve.csv` and `curve.svg`.
//!
//! ```sh
//! cargo run --release --example custom_law [-- OUT_DIR]   # default OUT_DIR = target/custom_law
//! ```

use std::path::PathBuf;

use ldpm::lab::axial::{model_from_mesostructure, run_axial, AxialTest, Direction, Platens};
use ldpm::lab::curve;
use ldpm::law::{FacetInfo, FacetLaw, FacetStrain};
use ldpm::math::{Mat3, Vec3};
use ldpm::mesostructure::Mesostructure;
use ldpm::solver::ExplicitOptions;
use ldpm::specimen::SpecimenSpec;

/// Scalar isotropic damage with exponential softening (see the module docs). Units: MPa, N/mm.
#[derive(Clone, Copy, Debug)]
struct ScalarDamage {
    /// Normal modulus E_N, MPa.
    e_n: f64,
    /// Shear-to-normal modulus ratio α = E_T/E_N.
    alpha: f64,
    /// Tensile strength σ_t, MPa.
    sigma_t: f64,
    /// Fracture energy G_t, N/mm.
    g_t: f64,
}

impl ScalarDamage {
    /// Validates the parameters (every one must be positive and finite, α ≤ 1).
    fn new(e_n: f64, alpha: f64, sigma_t: f64, g_t: f64) -> Result<Self, String> {
        for (name, v) in [
            ("E_N", e_n),
            ("alpha", alpha),
            ("sigma_t", sigma_t),
            ("G_t", g_t),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v}: must be positive and finite"));
            }
        }
        if alpha > 1.0 {
            return Err(format!("alpha = {alpha}: must be <= 1"));
        }
        Ok(Self {
            e_n,
            alpha,
            sigma_t,
            g_t,
        })
    }

    /// Elastic limit of the effective strain, ε₀ = σ_t / E_N.
    fn eps0(&self) -> f64 {
        self.sigma_t / self.e_n
    }

    /// Softening strain ε_s of a facet of length ℓ (mm), crack-band regularised.
    fn eps_s(&self, length: f64) -> f64 {
        let e0 = self.eps0();
        (self.g_t / (length * self.sigma_t) - 0.5 * e0).max(0.05 * e0)
    }
}

/// Per-facet history of [`ScalarDamage`].
// A downstream crate needs no serde dependency of its own: the derive goes through ldpm's.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, ldpm::serde::Serialize, ldpm::serde::Deserialize,
)]
#[serde(crate = "ldpm::serde")]
struct DamageState {
    /// Total strains `[e_N, e_M, e_L]`.
    e: [f64; 3],
    /// Traction `[σ_N, σ_M, σ_L]`, MPa.
    sigma: [f64; 3],
    /// History maximum κ of the effective strain.
    kappa: f64,
    /// Damage ω in [0, 1).
    omega: f64,
    /// Dissipated energy per unit facet area, N/mm.
    dissipated: f64,
}

impl FacetLaw for ScalarDamage {
    type State = DamageState;

    fn update(&self, info: &FacetInfo, committed: &DamageState, s: &FacetStrain) -> DamageState {
        let [en, em, el] = s.e;
        let eff = (en.max(0.0).powi(2) + self.alpha * (em * em + el * el)).sqrt();
        let kappa = committed.kappa.max(eff);
        let e0 = self.eps0();
        let (omega, dissipated) = if kappa > e0 {
            let es = self.eps_s(info.length);
            let x = (-(kappa - e0) / es).exp();
            let omega = 1.0 - e0 / kappa * x;
            let d = info.length * self.sigma_t * (0.5 * e0 + es * (1.0 - x) - 0.5 * kappa * x);
            (omega, d)
        } else {
            (0.0, 0.0)
        };
        let keep = 1.0 - omega;
        let et = self.alpha * self.e_n;
        let sn = if en > 0.0 {
            keep * self.e_n * en
        } else {
            self.e_n * en
        };
        DamageState {
            e: s.e,
            sigma: [sn, keep * et * em, keep * et * el],
            kappa,
            omega,
            dissipated,
        }
    }

    fn traction(state: &DamageState) -> Vec3 {
        Vec3::new(state.sigma[0], state.sigma[1], state.sigma[2])
    }

    /// Secant stiffness (the explicit solver does not need the consistent tangent).
    fn tangent(&self, _info: &FacetInfo, state: &DamageState) -> Mat3 {
        let keep = 1.0 - state.omega;
        let kn = if state.e[0] > 0.0 { keep } else { 1.0 };
        let et = self.alpha * self.e_n;
        Mat3::from_diagonal(&Vec3::new(kn * self.e_n, keep * et, keep * et))
    }

    fn elastic_moduli(&self) -> (f64, f64) {
        (self.e_n, self.alpha * self.e_n)
    }

    fn fields() -> &'static [&'static str] {
        &["damage", "kappa"]
    }

    fn field_values(&self, _info: &FacetInfo, state: &DamageState, out: &mut [f64]) {
        out[0] = state.omega;
        out[1] = state.kappa;
    }

    fn dissipated_energy(state: &DamageState) -> f64 {
        state.dissipated
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "target/custom_law".into()),
    );
    std::fs::create_dir_all(&out)?;

    // A 50 × 50 × 100 mm prism of the benchmark concrete (d0 = 6, da = 12 mm).
    let (lx, ly, lz) = (50.0, 50.0, 100.0);
    let spec = SpecimenSpec::benchmark_prism(lx, ly, lz)?;
    let (meso, gen) = Mesostructure::generate(&spec, 3)?;
    println!(
        "mesostructure: {} nodes ({} particles), {} tets, {} facets in {:.3} s",
        meso.nodes.len(),
        meso.nodes.n_particles(),
        meso.tets.len(),
        meso.facets.len(),
        gen.seconds
    );

    // E_N, α and σ_t of the benchmark set; G_t = l_t σ_t² / (2 E_N) with l_t = 500 mm.
    let law = ScalarDamage::new(60273.0, 0.25, 3.44, 0.049)?;

    // The same model builder the lab uses (cell masses, facet kinematics, law states).
    let model = model_from_mesostructure(&meso, law)?;
    println!(
        "model: {} nodes, {} facets",
        model.n_nodes(),
        model.n_facets()
    );

    let test = AxialTest {
        direction: Direction::Tension,
        platens: Platens::Grips,
        velocity: 2.0,
        ramp_time: 0.002,
        end_time: 0.03,
        area: lx * ly,
        rows: 500,
        vtu_every: 0,
        stop_below_peak_fraction: 0.0,
    };
    let solver = ExplicitOptions {
        mass_scaling: 400.0,
        energy_every: 10,
        ..ExplicitOptions::default()
    };
    let r = run_axial(&meso, law, &test, solver, None)?;
    let s = &r.summary;
    println!(
        "direct tension: peak stress {:.3} MPa at strain {:.3e}, initial modulus {:.0} MPa, \
         max energy error {:.2e}",
        s.peak_stress, s.strain_at_peak, s.initial_modulus, s.max_energy_error
    );
    if let Some(last) = r.curve.last() {
        println!(
            "final: stress {:.3} MPa, internal work {:.3} N·mm of which dissipated {:.3} N·mm; \
             {} steps of {:.3e} s in {:.2} s",
            last.stress, last.internal_work, last.dissipated_energy, r.steps, r.dt, r.wall_seconds
        );
    }
    let csv = out.join("curve.csv");
    let svg = out.join("curve.svg");
    curve::write_csv(&csv, &r.curve)?;
    curve::write_svg(&svg, "direct tension, scalar damage law", &r.curve)?;
    println!("wrote {} and {}", csv.display(), svg.display());
    Ok(())
}
