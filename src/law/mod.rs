//! Facet constitutive laws (formulation §6).
//!
//! A law maps the facet strain vector `(e_N, e_M, e_L)` (dimensionless, §4.2) and the volumetric
//! strain `e_V` of the facet's tetrahedron (§4.3) to the traction `(σ_N, σ_M, σ_L)` in MPa.
//!
//! Laws are *stateless* objects holding only parameters; the per-facet history lives in a small
//! typed [`FacetLaw::State`] owned by the caller (one per facet). [`FacetLaw::update`] is a pure
//! trial update from the committed state: the solver decides when a trial becomes committed, so
//! Newton iterations never corrupt the history.
//!
//! Implementations shipped with the crate:
//! - [`Elastic`]: linear elastic facets, `σ_N = E_N e_N`, `σ_T = E_T e_T` (§6.1);
//! - [`Ldpm2011`]: the full LDPM law of Cusatis et al. (2011) with its variants (§6.2–6.7).
//!
//! Users write their own law by implementing [`FacetLaw`] (see `examples/custom_law.rs`).

use crate::math::{Mat3, Vec3};

pub mod elastic;
pub mod ldpm2011;
pub mod params;

pub use elastic::{Elastic, ElasticState};
pub use ldpm2011::{Ldpm2011, Ldpm2011State, Regime};
pub use params::{FrictionSigmaN, HcVariant, LawVariants, Ldpm2011Params, RdvVariant};

/// Constant data of one facet that a law may need.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FacetInfo {
    /// Edge (centre-to-centre) length ℓ between the facet's two nodes, mm.
    pub length: f64,
    /// Area used in the mechanics (projected area A* by default), mm².
    pub area: f64,
}

impl FacetInfo {
    /// The facet's weight ℓA* in the internal forces, work and energies (§5.1, §5.3), mm³.
    #[inline(always)]
    pub fn weight(&self) -> f64 {
        self.length * self.area
    }
}

/// The strain input of one facet update.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FacetStrain {
    /// Total facet strains `[e_N, e_M, e_L]` in the facet frame `(n, m, l)`, dimensionless.
    pub e: [f64; 3],
    /// Volumetric strain `e_V = (V − V0)/(3 V0)` of the facet's tetrahedron, dimensionless.
    pub e_v: f64,
}

/// A facet constitutive law: the extension point for users' own laws.
///
/// Contract:
/// - `update` must be a pure function of `(self, info, committed, strain)`;
/// - the returned state carries the new traction (read with [`FacetLaw::traction`]) and the new
///   total strain, so that the next update can form increments from it;
/// - `State::default()` is the virgin, unstrained, stress-free state.
pub trait FacetLaw: Send + Sync {
    /// Per-facet history: a small `Copy` struct, serialisable for checkpoints.
    type State: Copy
        + Default
        + Send
        + Sync
        + std::fmt::Debug
        + serde::Serialize
        + serde::de::DeserializeOwned;

    /// Trial update from the committed state to the new total strain.
    fn update(
        &self,
        info: &FacetInfo,
        committed: &Self::State,
        strain: &FacetStrain,
    ) -> Self::State;

    /// Trial updates of many facets at once: `out[i] = self.update(&infos[i], &committed[i],
    /// &strains[i])` for every `i`.
    ///
    /// The slices are expected to have the same length; only the first
    /// `min` of the four lengths is processed. The default loops over [`FacetLaw::update`]; a law
    /// may override it with a faster form (e.g. one that overlaps the transcendental functions of
    /// different facets), but the results must be bit-identical to the loop.
    fn update_many(
        &self,
        infos: &[FacetInfo],
        committed: &[Self::State],
        strains: &[FacetStrain],
        out: &mut [Self::State],
    ) {
        for (((o, info), c), s) in out.iter_mut().zip(infos).zip(committed).zip(strains) {
            *o = self.update(info, c, s);
        }
    }

    /// [`FacetLaw::update_many`] in place: `states[i] = self.update(&infos[i], &states[i],
    /// &strains[i])` for every `i` (the first `min` of the three lengths), the same bits as
    /// `update_many` into a second slice. The explicit solver calls this form (it keeps no
    /// trial copy of the states). The default loops over [`FacetLaw::update`].
    fn update_many_in_place(
        &self,
        infos: &[FacetInfo],
        strains: &[FacetStrain],
        states: &mut [Self::State],
    ) {
        for ((st, info), s) in states.iter_mut().zip(infos).zip(strains) {
            *st = self.update(info, st, s);
        }
    }

    /// The total strain `[e_N, e_M, e_L]` a state was updated to, if the state records it (the
    /// contract above asks it to). A law that returns `Some` here lets [`crate::mechanics::Model`]
    /// keep no strain arrays of its own (24 bytes per facet less to store and stream every
    /// step); the default `None` keeps them. The value must be the strain given to the update
    /// that produced the state, bit for bit (`[0, 0, 0]` for `State::default()`), and a law
    /// answers `Some` for every state or for none (the model asks the default state once).
    fn strain(_state: &Self::State) -> Option<[f64; 3]> {
        None
    }

    /// Traction `[σ_N, σ_M, σ_L]` of a state, MPa.
    fn traction(state: &Self::State) -> Vec3;

    /// Tangent `∂σ/∂e` (MPa) at a state; defaults to the elastic moduli `diag(E_N, E_T, E_T)`.
    fn tangent(&self, _info: &FacetInfo, _state: &Self::State) -> Mat3 {
        let (en, et) = self.elastic_moduli();
        Mat3::from_diagonal(&Vec3::new(en, et, et))
    }

    /// Initial elastic moduli `(E_N, E_T)`, MPa.
    fn elastic_moduli(&self) -> (f64, f64);

    /// Largest normal modulus the law can show (e.g. `max(E0, E_d)`), MPa; used for stable
    /// time-step estimates. Defaults to `E_N`.
    fn max_normal_modulus(&self) -> f64 {
        self.elastic_moduli().0
    }

    /// Names of the scalar output fields of a state (e.g. crack opening, damage).
    fn fields() -> &'static [&'static str] {
        &[]
    }

    /// Writes the values of [`FacetLaw::fields`] for `state`, the state of the facet `info`,
    /// into `out` (same length). Called only when output is written, so derived quantities
    /// (e.g. a crack opening from the strain and the traction) belong here rather than in the
    /// state.
    fn field_values(&self, _info: &FacetInfo, _state: &Self::State, _out: &mut [f64]) {}

    /// Energy dissipated per unit facet area so far, N/mm (0 for laws that do not track it).
    fn dissipated_energy(_state: &Self::State) -> f64 {
        0.0
    }
}
