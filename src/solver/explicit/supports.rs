//! Normal supports during an explicit run ([`crate::mechanics::NormalSupport`]): the
//! velocities of the supported nodes are projected in the mass metric so that `n·Q^{n+1} = 0`
//! (see docs/solver.md, "Constraints between DOFs").

use super::{DofRole, Explicit};
use crate::error::{Error, Result};
use crate::mechanics::BoundaryConditions;

/// The normal supports of one node, with the inverse of their constraint mass matrix.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub(super) struct SupportNode {
    node: usize,
    /// Support indices (1 to 3) and their unit normals.
    items: Vec<(usize, crate::math::Vec3)>,
    /// `1/m` of the free translations (0 on constrained ones).
    minv: [f64; 3],
    /// Inverse of `S = N M_f⁻¹ Nᵀ` (identity-padded to 3×3).
    sinv: crate::math::Mat3,
}

/// Groups the normal supports per node and inverts their constraint mass matrices.
pub(super) fn build_supports(
    bcs: &BoundaryConditions,
    mass: &[f64],
    roles: &[DofRole],
) -> Result<Vec<SupportNode>> {
    use crate::math::Mat3;
    let mut order: Vec<(u32, usize)> = bcs
        .supports
        .iter()
        .enumerate()
        .map(|(k, s)| (s.node, k))
        .collect();
    order.sort_unstable();
    let mut out: Vec<SupportNode> = Vec::new();
    for (node, k) in order {
        let n = bcs.supports[k].normal;
        match out.last_mut() {
            Some(g) if g.node == node as usize => g.items.push((k, n)),
            _ => {
                let nd = node as usize;
                let minv = [0, 1, 2].map(|c| {
                    if roles[6 * nd + c] == DofRole::Free {
                        1.0 / mass[6 * nd + c]
                    } else {
                        0.0
                    }
                });
                out.push(SupportNode {
                    node: nd,
                    items: vec![(k, n)],
                    minv,
                    sinv: Mat3::identity(),
                });
            }
        }
    }
    for g in &mut out {
        let mut s = Mat3::identity();
        for (j, (_, nj)) in g.items.iter().enumerate() {
            for (l, (_, nl)) in g.items.iter().enumerate() {
                s[(j, l)] = (0..3).map(|c| nj[c] * nl[c] * g.minv[c]).sum();
            }
        }
        let scale = g.minv.iter().fold(0.0f64, |a, b| a.max(*b));
        let ok = s.determinant().abs() > 1e-12 * scale.powi(g.items.len() as i32);
        g.sinv = s.try_inverse().filter(|_| ok).ok_or_else(|| {
            let ks: Vec<usize> = g.items.iter().map(|p| p.0).collect();
            Error::Invalid(format!(
                "supports {ks:?} on node {}: the normals are linearly dependent or act only on \
                 constrained DOFs",
                g.node
            ))
        })?;
    }
    Ok(out)
}

impl Explicit {
    /// Normal reaction (N, along the normal) of normal support `k` at the last step.
    pub fn support_reaction(&self, k: usize) -> Option<f64> {
        (k < self.bcs.supports.len()).then(|| self.reactions[self.bcs.support_reaction_offset(k)])
    }

    /// Projects the velocities of the supported nodes so that `n·Q^{n+1} = 0` for every normal
    /// support, with the mass metric on the free translations; the normal reactions
    /// `λ = −y/Δt` (N) are added to the node forces.
    pub(super) fn support_velocities(&mut self) {
        let dt = self.dt;
        let nc = self.bcs.constraints.len() + 6 * self.ties.len();
        for g in &self.supports {
            let nd = g.node;
            let v = crate::math::Vec3::new(self.v_new[nd][0], self.v_new[nd][1], self.v_new[nd][2]);
            let q = crate::math::Vec3::new(self.q[nd][0], self.q[nd][1], self.q[nd][2]);
            let mut rho = crate::math::Vec3::zeros();
            for (j, (_, n)) in g.items.iter().enumerate() {
                rho[j] = n.dot(&v) + n.dot(&q) / dt;
            }
            let y = g.sinv * rho;
            for (j, (k, n)) in g.items.iter().enumerate() {
                let lambda = -y[j] / dt;
                self.reactions[nc + k] = lambda;
                for c in 0..3 {
                    if g.minv[c] > 0.0 {
                        self.v_new[nd][c] -= g.minv[c] * n[c] * y[j];
                        self.g_cur[6 * nd + c] += n[c] * lambda;
                    }
                }
            }
        }
    }
}
