//! Masses of the explicit integrator: the 6×6 node blocks of [`MassKind::Block`] and the
//! selective (nodal) mass scaling of [`ExplicitOptions::target_time_step`].

use super::ties::{build_ties, tie_spring_omega_sq};
use super::{dof_roles, DofRole, Explicit, ExplicitOptions, MassKind};
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::math::Mat6;
use crate::mechanics::{BoundaryConditions, Model};

/// What the selective mass scaling did (see [`ExplicitOptions::target_time_step`]).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub(super) struct Selective {
    /// Mass factor per node (empty without selective scaling).
    pub(super) factors: Vec<f64>,
    /// Added translational mass, t.
    pub(super) added_mass: f64,
    /// Total translational mass before the selective scaling (nodes and tie bodies), t.
    pub(super) total_mass: f64,
    pub(super) scaled_nodes: usize,
}

/// The block masses of `kind` and their diagonal per DOF with the smallest eigenvalue `μ_min`
/// of the diagonally normalised blocks (1 for [`MassKind::Lumped`], which has none). Errors on
/// a model without block masses or on a block that is not symmetric positive definite.
#[allow(clippy::type_complexity)]
pub(super) fn block_masses<L: FacetLaw>(
    model: &Model<L>,
    kind: MassKind,
) -> Result<(Option<Vec<Mat6>>, Option<Vec<f64>>, f64)> {
    let nn = model.n_nodes();
    Ok(match kind {
        MassKind::Lumped => (None, None, 1.0),
        MassKind::Block => {
            let b = model.masses().block.clone().ok_or_else(|| {
                Error::param(
                    "mass",
                    "Block",
                    "the model has no block masses (Masses::block)",
                )
            })?;
            let mut diag = Vec::with_capacity(6 * nn);
            let mut mu: f64 = f64::INFINITY;
            for (n, m) in b.iter().enumerate() {
                let d = m.diagonal();
                if !d.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(Error::param(
                        &format!("masses.block[{n}]"),
                        format!("{:?}", d.as_slice()),
                        "the diagonal must be finite and > 0",
                    ));
                }
                let s = d.map(|v| 1.0 / v.sqrt());
                let nrm = Mat6::from_fn(|r, c| m[(r, c)] * s[r] * s[c]);
                let lmin = nrm.symmetric_eigenvalues().min();
                if lmin.is_nan() || lmin <= 0.0 {
                    return Err(Error::param(
                        &format!("masses.block[{n}]"),
                        lmin,
                        "must be symmetric positive definite",
                    ));
                }
                mu = mu.min(lmin);
                diag.extend(d.iter().copied());
            }
            (Some(b), Some(diag), mu)
        }
    })
}

/// Per node: the block with the non-free rows/columns replaced by the identity, inverted
/// (`None` without blocks).
pub(super) fn block_inverses(
    blocks: Option<&[Mat6]>,
    roles: &[DofRole],
) -> Result<Option<Vec<Mat6>>> {
    let Some(b) = blocks else {
        return Ok(None);
    };
    let mut inv = Vec::with_capacity(b.len());
    for (n, m) in b.iter().enumerate() {
        let mut a = *m;
        for c in 0..6 {
            if roles[6 * n + c] != DofRole::Free {
                for k in 0..6 {
                    a[(c, k)] = 0.0;
                    a[(k, c)] = 0.0;
                }
                a[(c, c)] = 1.0;
            }
        }
        inv.push(a.try_inverse().ok_or_else(|| {
            Error::param(
                &format!("masses.block[{n}]"),
                "singular",
                "must be invertible",
            )
        })?);
    }
    Ok(Some(inv))
}

/// Selective mass scaling to `target` (s): the admissible lattice bound is
/// `ω_L² = (2·safety/target)² − ω_spring²` with the tie springs' `ω_spring²` on the bodies
/// before the scaling (raising tied node masses only lowers it, so the final bound
/// `ω_L² + ω_spring²` stays below `(2·safety/target)²`); each node's masses are multiplied by
/// the factor of [`crate::solver::timestep::selective_mass_factors`].
pub(super) fn selective_scaling<L: FacetLaw>(
    model: &mut Model<L>,
    bcs: &BoundaryConditions,
    opts: &ExplicitOptions,
    target: f64,
) -> Result<Selective> {
    let nn = model.n_nodes();
    let mass: Vec<f64> = model.masses().lumped_dofs();
    let mut roles = dof_roles(bcs, nn)?;
    let ties = build_ties(model, bcs, &mass, opts, &mut roles)?;
    let w_spring2 = tie_spring_omega_sq(&ties);
    let w_target = 2.0 * opts.safety / target;
    let w_lattice2 = w_target * w_target - w_spring2;
    if !(w_lattice2.is_finite() && w_lattice2 > 0.0) {
        return Err(Error::param(
            "target_time_step",
            target,
            &format!(
                "the rigid ties' springs alone limit the step to {:e} s (safety {}); \
                 node mass scaling cannot reach the target",
                opts.safety * 2.0 / w_spring2.sqrt(),
                opts.safety
            ),
        ));
    }
    let rows = crate::solver::timestep::gershgorin_rows(model);
    let factors = crate::solver::timestep::selective_mass_factors(&rows, &mass, w_lattice2)?;
    let lumped = &model.masses().lumped;
    let mut added = 0.0;
    let mut scaled = 0;
    for (m, f) in lumped.iter().zip(&factors) {
        if *f > 1.0 {
            added += (f - 1.0) * m[0];
            scaled += 1;
        }
    }
    let tie_mass: f64 = bcs
        .ties
        .iter()
        .filter_map(|t| t.mass)
        .map(|m| (m[(0, 0)] + m[(1, 1)] + m[(2, 2)]) / 3.0 * opts.mass_scaling)
        .sum();
    let total = lumped.iter().map(|m| m[0]).sum::<f64>() + tie_mass;
    if scaled > 0 {
        model.scale_node_masses(&factors)?;
    }
    Ok(Selective {
        factors,
        added_mass: added,
        total_mass: total,
        scaled_nodes: scaled,
    })
}

impl Explicit {
    /// Translational mass added by the selective mass scaling, t (0 without it).
    pub fn added_mass(&self) -> f64 {
        self.selective.added_mass
    }

    /// Added translational mass over the model's total translational mass (nodes and rigid
    /// ties' added masses) before the selective scaling (0 without it).
    pub fn added_mass_fraction(&self) -> f64 {
        if self.selective.total_mass > 0.0 {
            self.selective.added_mass / self.selective.total_mass
        } else {
            0.0
        }
    }

    /// Number of nodes whose mass the selective scaling raised.
    pub fn scaled_nodes(&self) -> usize {
        self.selective.scaled_nodes
    }

    /// Selective mass factor of every node (empty without selective scaling).
    pub fn node_mass_factors(&self) -> &[f64] {
        &self.selective.factors
    }
}
