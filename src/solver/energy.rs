//! Energy bookkeeping of a run (formulation §5.3, §7.1).

/// Energies of a run since its start, N·mm.
///
/// Works are accumulated with the trapezoidal rule on the node DOFs,
/// `ΔW = ½(F^{n−1} + F^n)·(Q^n − Q^{n−1})`, for the internal forces (`internal_work`), the
/// external loads plus the reactions of the constraints (`external_work`) and the
/// mass-proportional damping forces (`damping_work`). The kinetic energy at step n is the one the
/// leapfrog conserves, `½ V^{n−½}·M V^{n+½}`. With these definitions the balance
/// `W_ext − W_int − W_damp − (E_kin − E_kin,0)` vanishes up to rounding for any law.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Energy {
    /// Work of the loads and of the reactions of the constrained DOFs.
    pub external_work: f64,
    /// Work of the internal (facet) forces.
    pub internal_work: f64,
    /// Work of the damping forces (energy removed by damping).
    pub damping_work: f64,
    /// Kinetic energy `½ V^{n−½}·M V^{n+½}`.
    pub kinetic: f64,
    /// Kinetic energy at the first step.
    pub initial_kinetic: f64,
    /// Elastic energy of the facets `½ Σ ℓA* σ·e` (updated every `energy_every` steps).
    pub elastic: f64,
    /// Energy dissipated by the facet laws `Σ A* D_f` (updated every `energy_every` steps).
    pub dissipated: f64,
}

impl Energy {
    /// Relative balance error `(W_ext − W_int − W_damp − ΔE_kin) / max(|W_ext|, |W_int|,
    /// E_kin, E_kin,0)` (0 when all are zero).
    pub fn balance_error(&self) -> f64 {
        let num = self.external_work
            - self.internal_work
            - self.damping_work
            - (self.kinetic - self.initial_kinetic);
        let den = self
            .external_work
            .abs()
            .max(self.internal_work.abs())
            .max(self.kinetic.abs())
            .max(self.initial_kinetic.abs());
        if den > 0.0 {
            num / den
        } else {
            0.0
        }
    }
}
