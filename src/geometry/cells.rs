//! Polyhedral cells: volume, mass, first moment and inertia (formulation §5.2).
//!
//! The cell of node `N` is the union of the cones from `x_N` over the facets that have `N` as
//! an end (§3.5). Each cone is a sub-tet `(x_N, P1, P2, P3)` with `d_k = P_k − x_N` and the
//! *signed* volume `V_s` stored in [`Facet::sub_volumes`], so that the cells partition the mesh
//! exactly even where facets fold. For one sub-tet and density `ρ` (§5.2):
//!
//! * mass `m = ρ V_s`;
//! * first moment about the node `S = m (d1 + d2 + d3)/4`;
//! * second moments `R = ∫ρ r rᵀ dV = (m/20)[Σ_k d_k d_kᵀ + (Σ_k d_k)(Σ_k d_k)ᵀ]`;
//! * inertia about the node `J = tr(R) I − R`;
//!
//! and the node's 6×6 mass block, for the generalized velocity `[u̇; θ̇]`, is the sum of
//!
//! ```text
//!     M = [ m I₃    −[S]× ]        ½ [u̇; θ̇]ᵀ M [u̇; θ̇] = ½ ∫ρ |u̇ + θ̇ × r|² dV.
//!         [ [S]×      J   ]
//! ```
//!
//! The lumped form is `diag(M) = (m, m, m, J_xx, J_yy, J_zz)`, as used by the explicit reference
//! codes (§5.2).

use crate::error::{Error, Result};
use crate::geometry::facet::Facet;
use crate::math::{skew, Mat3, Mat6, Vec3, Vec6};

/// Mass block of one sub-tet `(x_N, P1, P2, P3)` of signed volume `volume` (mm³) and density
/// `rho` (t/mm³), about the node `x_N` (§5.2), in t and t·mm, t·mm².
pub fn sub_tet_mass(x_n: &Vec3, p: &[Vec3; 3], volume: f64, rho: f64) -> Mat6 {
    let m = rho * volume;
    let d = p.map(|pk| pk - x_n);
    let sum = d[0] + d[1] + d[2];
    let s = sum * (m / 4.0);
    let mut r = sum * sum.transpose();
    for dk in &d {
        r += dk * dk.transpose();
    }
    r *= m / 20.0;
    let j = Mat3::identity() * r.trace() - r;
    let sk = skew(&s);
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Mat3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-sk));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&sk);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&j);
    out
}

/// Volumes and masses of the polyhedral cells of all nodes (§3.5, §5.2).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Cells {
    /// Cell volume of each node, mm³ (`V_I = Σ v_I` over the facets with `I` as an end).
    pub volume: Vec<f64>,
    /// Consistent 6×6 mass block of each node about the node, for `[u̇; θ̇]` (t, t·mm, t·mm²).
    pub mass_block: Vec<Mat6>,
    /// Lumped mass `diag(mass_block)` of each node: `(m, m, m, J_xx, J_yy, J_zz)`.
    pub mass_lumped: Vec<Vec6>,
}

impl Cells {
    /// Cell volumes and masses of `positions.len()` nodes from the facets of a tessellation
    /// and the density `rho` (t/mm³, ≥ 0).
    ///
    /// Errors: `rho` not finite or negative, or a facet naming a node outside `positions`.
    /// Accumulation is sequential in facet order, so the result is deterministic.
    pub fn compute(positions: &[Vec3], facets: &[Facet], rho: f64) -> Result<Cells> {
        crate::error::check_non_negative("rho", rho)?;
        let n = positions.len();
        let mut volume = vec![0.0; n];
        let mut mass_block = vec![Mat6::zeros(); n];
        for (f, facet) in facets.iter().enumerate() {
            for side in 0..2 {
                let id = facet.nodes[side] as usize;
                if id >= n {
                    return Err(Error::Geometry(format!(
                        "facet {f} joins node {id}, but there are only {n} nodes"
                    )));
                }
                let v = facet.sub_volumes[side];
                volume[id] += v;
                mass_block[id] += sub_tet_mass(&positions[id], &facet.vertices, v, rho);
            }
        }
        let mass_lumped = mass_block.iter().map(|m| m.diagonal()).collect();
        Ok(Cells {
            volume,
            mass_block,
            mass_lumped,
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.volume.len()
    }

    /// True when there are no nodes.
    pub fn is_empty(&self) -> bool {
        self.volume.is_empty()
    }

    /// Sum of the cell volumes, mm³ (equals the sum of the tet volumes).
    pub fn total_volume(&self) -> f64 {
        self.volume.iter().sum()
    }

    /// Total mass, t.
    pub fn total_mass(&self) -> f64 {
        self.mass_block.iter().map(|m| m[(0, 0)]).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact degree-2 quadrature on a tet (4 points, barycentric (a, b, b, b)).
    fn quad2(x: &[Vec3; 4], f: impl Fn(&Vec3) -> f64) -> f64 {
        let a = 0.585_410_196_624_968_5;
        let b = 0.138_196_601_125_010_5;
        let vol = ((x[1] - x[0]).dot(&(x[2] - x[0]).cross(&(x[3] - x[0])))).abs() / 6.0;
        let mut s = 0.0;
        for i in 0..4 {
            let mut p = Vec3::zeros();
            for (j, xj) in x.iter().enumerate() {
                p += xj * if i == j { a } else { b };
            }
            s += f(&p);
        }
        s * vol / 4.0
    }

    #[test]
    fn sub_tet_block_reproduces_kinetic_energy() {
        let xn = Vec3::new(0.3, -0.2, 0.5);
        let p = [
            Vec3::new(1.5, 0.1, 0.4),
            Vec3::new(0.2, 1.3, 0.7),
            Vec3::new(0.6, 0.4, 2.1),
        ];
        let d = p.map(|q| q - xn);
        let vol = d[0].dot(&d[1].cross(&d[2])) / 6.0;
        assert!(vol > 0.0);
        let rho = 2.4e-9;
        let m = sub_tet_mass(&xn, &p, vol, rho);
        let u = Vec3::new(0.7, -1.1, 0.4);
        let w = Vec3::new(-0.3, 0.8, 1.9);
        let q = Vec6::new(u.x, u.y, u.z, w.x, w.y, w.z);
        let e_block = 0.5 * q.dot(&(m * q));
        let e_quad = 0.5
            * rho
            * quad2(&[xn, p[0], p[1], p[2]], |x| {
                (u + w.cross(&(x - xn))).norm_squared()
            });
        assert!(
            (e_block - e_quad).abs() <= 1e-12 * e_quad,
            "{e_block} vs {e_quad}"
        );
        assert!((m - m.transpose()).norm() < 1e-12 * m.norm());
    }
}
