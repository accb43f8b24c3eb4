//! The rectangular prism `[0,LX]×[0,LY]×[0,LZ]` (mm).

use super::profile::{extrusion_domain, Axis, Extrusion, Piece, Region};
use crate::error::{check_positive, Result};

/// A rectangular prism `[0,LX]×[0,LY]×[0,LZ]`, mm.
#[derive(Clone, Debug)]
pub struct Prism {
    /// Edge lengths `[LX, LY, LZ]`, mm.
    pub size: [f64; 3],
    ext: Extrusion,
}

impl Prism {
    /// A prism of edge lengths `lx`, `ly`, `lz` (mm, all > 0).
    pub fn new(lx: f64, ly: f64, lz: f64) -> Result<Self> {
        check_positive("LX", lx)?;
        check_positive("LY", ly)?;
        check_positive("LZ", lz)?;
        let c = [[0.0, 0.0], [lx, 0.0], [lx, ly], [0.0, ly]];
        let pieces = (0..4)
            .map(|i| Piece::Seg {
                a: c[i],
                b: c[(i + 1) % 4],
            })
            .collect();
        let region = Region::Rect {
            a: lx,
            b: ly,
            cuts: Vec::new(),
        };
        Ok(Self {
            size: [lx, ly, lz],
            ext: Extrusion::new(region, pieces, lx * ly, Axis::Z, lz),
        })
    }
}

extrusion_domain!(Prism, "prism");

#[cfg(test)]
mod tiny_tests {
    use super::*;
    use crate::domain::Domain;
    use rand::SeedableRng;

    #[test]
    fn a_1e_200_mm_prism_is_an_error_not_a_panic() {
        // Its squared edge lengths underflow: the profile used to lose every piece and index an
        // empty chain (profile.rs, `Extrusion::features`).
        let p = Prism::new(1e-200, 1e-200, 1e-200).unwrap();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        assert_eq!(p.thinnest_gap(9.0), None);
        let e = p.surface_nodes(9.0, &mut rng).unwrap_err().to_string();
        assert!(e.contains("degenerate") && e.contains("prism"), "{e}");
        // And through the specimen layer: the size check names the size and the unit.
        let e = crate::domain::from_spec("prism", &[1e-200, 1e-200, 1e-200], None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("LX = 1e-200") && e.contains("mm"), "{e}");
    }
}
