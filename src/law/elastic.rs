//! Linear elastic facets (formulation §6.1): `σ_N = E_N e_N`, `σ_M = E_T e_M`, `σ_L = E_T e_L`.

use super::{FacetInfo, FacetLaw, FacetStrain};
use crate::error::{check_positive, Error, Result};
use crate::math::Vec3;

/// Linear elastic facet law with normal modulus `e_n = E0` and shear modulus `e_t = α E0` (MPa).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Elastic {
    /// Normal modulus E_N, MPa.
    pub e_n: f64,
    /// Shear modulus E_T, MPa.
    pub e_t: f64,
}

impl Elastic {
    /// `E_N = e0`, `E_T = alpha·e0`; `e0` (MPa) must be > 0 and `alpha` in (0, 1].
    pub fn new(e0: f64, alpha: f64) -> Result<Self> {
        check_positive("e0", e0)?;
        if !(alpha.is_finite() && alpha > 0.0 && alpha <= 1.0) {
            return Err(Error::param("alpha", alpha, "must be in (0, 1]"));
        }
        Ok(Self {
            e_n: e0,
            e_t: alpha * e0,
        })
    }
}

/// State of an [`Elastic`] facet: strain and traction.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ElasticState {
    /// Total strains `[e_N, e_M, e_L]`.
    pub e: [f64; 3],
    /// Traction `[σ_N, σ_M, σ_L]`, MPa.
    pub sigma: [f64; 3],
}

impl FacetLaw for Elastic {
    type State = ElasticState;

    #[inline]
    fn update(
        &self,
        _info: &FacetInfo,
        _committed: &ElasticState,
        s: &FacetStrain,
    ) -> ElasticState {
        ElasticState {
            e: s.e,
            sigma: [self.e_n * s.e[0], self.e_t * s.e[1], self.e_t * s.e[2]],
        }
    }

    #[inline]
    fn strain(state: &ElasticState) -> Option<[f64; 3]> {
        Some(state.e)
    }

    #[inline]
    fn traction(state: &ElasticState) -> Vec3 {
        Vec3::new(state.sigma[0], state.sigma[1], state.sigma[2])
    }

    fn elastic_moduli(&self) -> (f64, f64) {
        (self.e_n, self.e_t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_moduli_and_validation() {
        let l = Elastic::new(40000.0, 0.25).unwrap();
        assert_eq!(l.elastic_moduli(), (40000.0, 10000.0));
        let info = FacetInfo {
            length: 1.0,
            area: 1.0,
        };
        let s = l.update(
            &info,
            &ElasticState::default(),
            &FacetStrain {
                e: [1e-4, -2e-4, 3e-4],
                e_v: 0.0,
            },
        );
        for (x, y) in s.sigma.iter().zip([4.0, -2.0, 3.0]) {
            assert!((x - y).abs() < 1e-12);
        }
        assert!(Elastic::new(-1.0, 0.25)
            .unwrap_err()
            .to_string()
            .contains("e0"));
        assert!(Elastic::new(1.0, 0.0)
            .unwrap_err()
            .to_string()
            .contains("alpha"));
    }
}
