//! Macroscopic (Love–Weber) stress of a region (formulation §5.3).

use super::model::Model;
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat3, Vec3};

impl<L: FacetLaw> Model<L> {
    /// Love–Weber stress `σ̄ = (1/V) Σ_F ℓ A* n ⊗ t` (§5.3) of the facets `facets` in a region of
    /// volume `volume` (mm³), MPa, from the current tractions. Row index follows `n`, column
    /// index `t`; the result is not symmetrised.
    pub fn macro_stress(
        &self,
        facets: impl IntoIterator<Item = usize>,
        volume: f64,
    ) -> Result<Mat3> {
        check_positive("volume", volume)?;
        let mut s = Mat3::zeros();
        for k in facets {
            if k >= self.n_facets() {
                return Err(Error::Invalid(format!(
                    "macro_stress: facet {k} out of range ({} facets)",
                    self.n_facets()
                )));
            }
            let info = self.facet_info(k);
            let [n, m, l] = self.facet_frame(k);
            let tr = self.traction(k);
            let t: Vec3 = n * tr[0] + m * tr[1] + l * tr[2];
            s += n * t.transpose() * info.weight();
        }
        Ok(s / volume)
    }

    /// Love–Weber stress of the facets whose centroid satisfies `inside` (mm), over `volume`.
    pub fn macro_stress_where(&self, inside: impl Fn(&Vec3) -> bool, volume: f64) -> Result<Mat3> {
        let sel: Vec<usize> = (0..self.n_facets())
            .filter(|&k| inside(&self.facet_centroid(k)))
            .collect();
        self.macro_stress(sel, volume)
    }
}
