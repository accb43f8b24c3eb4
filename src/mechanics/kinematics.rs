//! Rigid-body kinematics of LDPM cells and facet strains (formulation §4).
//!
//! Every node `I` carries six generalized DOFs `Q_I = [u_I; θ_I]` (translation in mm, small
//! rotation vector in rad). The cell of node `I` moves rigidly (§4.1):
//!
//! ```text
//! u(x) = u_I + θ_I × (x − x_I) = A_I(x) Q_I,   A_I(x) = [ I₃ | −[x − x_I]× ]
//! ```
//!
//! The displacement jump of a facet between `I` and `J` is evaluated at the facet centroid `x_C`
//! (§4.2), `[[u_C]] = A_J(x_C) Q_J − A_I(x_C) Q_I`, and projected on the facet frame `(n, m, l)`
//! over the centre-to-centre length ℓ = |x_J − x_I| to give the facet strains `(e_N, e_M, e_L)`.
//! The volumetric strain of a tetrahedron (§4.3) is `e_V = (V − V0)/(3 V0)`.
//!
//! Everything here is small-strain: frames, lengths and arms are those of the initial
//! configuration.

use crate::geometry::Facet;
use crate::math::{skew, Vec3, Vec6};
use nalgebra::SMatrix;

/// The rigid-body map `A_I = [ I₃ | −[r]× ]` of §4.1, with `r = x − x_I` (mm).
///
/// `rigid_map(r) * Q_I = u_I + θ_I × r` is the displacement (mm) at the point `x_I + r` of a cell
/// moving rigidly with its node.
pub fn rigid_map(r: &Vec3) -> SMatrix<f64, 3, 6> {
    let mut a = SMatrix::<f64, 3, 6>::zeros();
    a.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&crate::math::Mat3::identity());
    a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    a
}

/// Displacement (mm) of the point `x_node + r` of a rigidly moving cell with DOFs `q`.
#[inline]
fn rigid_displacement(q: &Vec6, r: &Vec3) -> Vec3 {
    let u = Vec3::new(q[0], q[1], q[2]);
    let th = Vec3::new(q[3], q[4], q[5]);
    u + th.cross(r)
}

/// Displacement jump `[[u_C]] = A_J(x_C) Q_J − A_I(x_C) Q_I` at the facet centroid (§4.2), mm.
///
/// `x_i`, `x_j` are the initial positions of the facet's first and second node (mm), `q_i`, `q_j`
/// their DOFs `[u; θ]` (mm, rad).
pub fn facet_jump(facet: &Facet, x_i: &Vec3, x_j: &Vec3, q_i: &Vec6, q_j: &Vec6) -> Vec3 {
    let c = facet.centroid;
    rigid_displacement(q_j, &(c - x_j)) - rigid_displacement(q_i, &(c - x_i))
}

/// Facet strains `[e_N, e_M, e_L] = [[u_C]]·(n, m, l)/ℓ` (§4.2), dimensionless.
///
/// ℓ is [`Facet::length`] (the centre-to-centre edge length) and `(n, m, l)` the facet's
/// mechanics frame.
pub fn facet_strain(facet: &Facet, x_i: &Vec3, x_j: &Vec3, q_i: &Vec6, q_j: &Vec6) -> [f64; 3] {
    let jump = facet_jump(facet, x_i, x_j, q_i, q_j);
    let inv = 1.0 / facet.length;
    [
        facet.n.dot(&jump) * inv,
        facet.m.dot(&jump) * inv,
        facet.l.dot(&jump) * inv,
    ]
}

/// Which definition of the tetrahedron volumetric strain e_V is used (formulation §4.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum VolumetricStrain {
    /// `e_V = (V − V0)/(3 V0)` with V from the current positions `x + u` (default; Chrono,
    /// JAX-LDPM).
    #[default]
    Nonlinear,
    /// First-order volume change `e_V = Σ_a ∇_a V0 · u_a /(3 V0)` (the OAS reference histories).
    Linear,
}

/// Signed volume `det[x1 − x0, x2 − x0, x3 − x0]/6` of a tetrahedron, mm³.
#[inline]
pub fn signed_volume(x: &[Vec3; 4]) -> f64 {
    (x[1] - x[0]).dot(&(x[2] - x[0]).cross(&(x[3] - x[0]))) / 6.0
}

/// Gradients `∂V/∂x_a` (mm²) of the signed tetrahedron volume with respect to its four vertices.
#[inline]
pub fn volume_gradients(x: &[Vec3; 4]) -> [Vec3; 4] {
    let d1 = x[1] - x[0];
    let d2 = x[2] - x[0];
    let d3 = x[3] - x[0];
    let g1 = d2.cross(&d3) / 6.0;
    let g2 = d3.cross(&d1) / 6.0;
    let g3 = d1.cross(&d2) / 6.0;
    [-(g1 + g2 + g3), g1, g2, g3]
}

/// Volumetric strain `e_V` of a tetrahedron (§4.3), dimensionless.
///
/// `x0` are the initial vertex positions (mm), `u` the vertex translations (mm). Signed volumes
/// are used, so the orientation of the tetrahedron does not matter. A degenerate initial tet
/// (V0 = 0) gives a non-finite value; [`crate::mechanics::Model`] rejects such tets at
/// construction.
pub fn tet_volumetric_strain(x0: &[Vec3; 4], u: &[Vec3; 4], mode: VolumetricStrain) -> f64 {
    let v0 = signed_volume(x0);
    match mode {
        VolumetricStrain::Nonlinear => {
            let x = [x0[0] + u[0], x0[1] + u[1], x0[2] + u[2], x0[3] + u[3]];
            (signed_volume(&x) - v0) / (3.0 * v0)
        }
        VolumetricStrain::Linear => {
            let g = volume_gradients(x0);
            let dv: f64 = (0..4).map(|a| g[a].dot(&u[a])).sum();
            dv / (3.0 * v0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_map_is_translation_plus_cross() {
        let r = Vec3::new(0.3, -1.2, 2.0);
        let q = Vec6::new(1.0, 2.0, 3.0, -0.1, 0.2, 0.05);
        let a = rigid_map(&r) * q;
        assert!((a - rigid_displacement(&q, &r)).norm() < 1e-15);
    }

    #[test]
    fn volumetric_strain_of_uniform_dilation() {
        // u = ε x with ε = 1e-3 I: V = (1+ε)³ V0 → e_V = ((1+ε)³ − 1)/3; linear: ε.
        let x0 = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ];
        let eps = 1e-3;
        let u = [x0[0] * eps, x0[1] * eps, x0[2] * eps, x0[3] * eps];
        let nl = tet_volumetric_strain(&x0, &u, VolumetricStrain::Nonlinear);
        let li = tet_volumetric_strain(&x0, &u, VolumetricStrain::Linear);
        assert!((nl - ((1.0 + eps).powi(3) - 1.0) / 3.0).abs() < 1e-15);
        assert!((li - eps).abs() < 1e-15);
        // Negative orientation gives the same strain.
        let x1 = [x0[0], x0[2], x0[1], x0[3]];
        let u1 = [u[0], u[2], u[1], u[3]];
        let nl1 = tet_volumetric_strain(&x1, &u1, VolumetricStrain::Nonlinear);
        assert!((nl1 - nl).abs() < 1e-15);
    }
}
