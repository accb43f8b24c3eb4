//! Energy bookkeeping of a run (formulation §5.3, §7.1).

/// Energies of a run since its start, N·mm.
///
/// Works are accumulated with the trapezoidal rule on the node DOFs,
/// `ΔW = ½(F^{n−1} + F^n)·(Q^n − Q^{n−1})`, for the internal forces (`internal_work`), the
/// external loads plus the reactions of the constraints (`external_work`) and the
/// mass-proportional damping forces (`damping_work`). The kinetic energy at step n is the one the
/// leapfrog conserves, `½ V^{n−½}·M V^{n+½}`. With these definitions the balance
/// `W_ext − W_int − W_damp − (E_kin − E_kin,0)` vanishes up to rounding for any law — also for
/// an unstable run, whose growing modes make this kinetic energy negative:
/// [`Energy::balance_error`] checks the bookkeeping, [`Energy::energy_error`] (the one the
/// lab reports) also sees the instability (docs/solver.md, "Energy balance").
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
        self.relative_balance(self.kinetic, self.initial_kinetic)
    }

    /// `(W_ext − W_int − W_damp − (k − k0)) / max(|W_ext|, |W_int|, |E_kin|, |E_kin,0|)`, 0
    /// when all are zero.
    fn relative_balance(&self, k: f64, k0: f64) -> f64 {
        let num = self.external_work - self.internal_work - self.damping_work - (k - k0);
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

    /// Relative error of the energy balance against a physically admissible one: as
    /// [`Self::balance_error`] with the kinetic energies replaced by their lower bound,
    /// `max(E_kin, 0)`. Equal to it while `E_kin ≥ 0` (every stable run whose kinetic energy
    /// is not carried by modes at the stability limit); an unstable run, where
    /// `½ V^{n−½}·M V^{n+½}` turns negative, shows `|E_kin|/max(…)` here.
    pub fn energy_error(&self) -> f64 {
        self.relative_balance(self.kinetic.max(0.0), self.initial_kinetic.max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energy_error_sees_negative_kinetic_energy() {
        // Balanced bookkeeping (W_ext = W_int + ΔE_kin) with E_kin = −5: the identity holds,
        // the admissible balance misses by 5 of a scale of 15.
        let e = Energy {
            external_work: 10.0,
            internal_work: 15.0,
            kinetic: -5.0,
            ..Energy::default()
        };
        assert_eq!(e.balance_error(), 0.0);
        approx::assert_relative_eq!(e.energy_error(), -5.0 / 15.0, epsilon = 1e-15);
        // Non-negative kinetic energy: both are the same.
        let ok = Energy {
            external_work: 10.0,
            internal_work: 7.0,
            kinetic: 3.0,
            ..Energy::default()
        };
        assert_eq!(ok.energy_error(), ok.balance_error());
    }
}
