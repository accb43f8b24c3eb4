//! Guards of an explicit run: the check of a fixed time step at construction
//! ([`super::StepCheck`]), the blow-up guard at every step
//! ([`super::ExplicitOptions::blowup_guard`]) and the step budget of a run ([`step_count`]).

use super::{Explicit, ExplicitOptions, MassKind, StepCheck};
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::mechanics::Model;

/// Most steps a run may be asked for (10¹²: about a year at 30 000 steps/s).
pub const MAX_STEPS: f64 = 1e12;

/// Steps of `dt` (s) needed to cover `duration` (s), `ceil(duration/dt)`; an error naming
/// `end_time` when that is not a finite number of at most [`MAX_STEPS`] steps.
pub fn step_count(duration: f64, dt: f64) -> Result<usize> {
    let n = (duration / dt).ceil();
    if !(n.is_finite() && (0.0..=MAX_STEPS).contains(&n)) {
        return Err(Error::param(
            "end_time",
            duration,
            &format!("needs {n:e} steps of {dt:e} s: a run is limited to {MAX_STEPS:e} steps"),
        ));
    }
    Ok(n as usize)
}

/// [`StepCheck`] of a fixed step `dt` above the stable estimate `stable_dt` (s), with the
/// rigid ties' highest spring `ω²` `w_spring2` (rad²/s²); `constrained` when rigid ties or
/// normal supports restrict the motion (then the unconstrained critical step is only a lower
/// bound of the true one and [`StepCheck::Critical`] refuses nothing).
pub(super) fn check_fixed_step<L: FacetLaw>(
    model: &Model<L>,
    opts: &ExplicitOptions,
    dt: f64,
    stable_dt: f64,
    w_spring2: f64,
    constrained: bool,
) -> Result<()> {
    let auto = opts.safety * stable_dt;
    let limit = match (opts.step_check, opts.mass) {
        (StepCheck::Off, _) => return Ok(()),
        (StepCheck::Critical, MassKind::Lumped) if constrained => return Ok(()),
        (StepCheck::Estimate, _) | (StepCheck::Critical, MassKind::Block) => {
            return Err(Error::param(
                "dt",
                dt,
                &format!(
                    "is above the stable estimate {stable_dt:.4e} s of this model (2/ω_max, \
                     Gershgorin bound with the scaled masses, formulation §7.1); the automatic \
                     step would be {auto:.4e} s ({} × the estimate)",
                    opts.safety
                ),
            ))
        }
        (StepCheck::Critical, MassKind::Lumped) => {
            let w = crate::solver::timestep::power_omega_max(model, 1000, 1e-7)?;
            let w2 = w * w + w_spring2;
            if w2 > 0.0 {
                2.0 / w2.sqrt()
            } else {
                f64::INFINITY
            }
        }
    };
    if dt > limit {
        return Err(Error::param(
            "dt",
            dt,
            &format!(
                "is above the critical step {limit:.4e} s of this model (2/ω_max, ω_max by power \
                 iteration): the run would be unstable; the stable estimate is {stable_dt:.4e} s \
                 and the automatic step {auto:.4e} s"
            ),
        ));
    }
    Ok(())
}

impl Explicit {
    /// Blow-up guard on the kinetic energy `K = ½ V^{n−½}·M V^{n+½}` of step `n` (time `t`,
    /// s). The leapfrog conserves `K + U` exactly (U the elastic energy) and, below the
    /// critical step, `K + U ≥ 0` with `K ≥ −(θ²/4)/(1 − θ²/4) · (W_ext + E_kin,0)` for a mode
    /// at `θ = ωΔt` (≥ −2.6 × the energy put in at θ = 1.7, the automatic step with a tight
    /// estimate). A growing (unstable) mode has `K = −U` with U growing without bound, while
    /// the energy put in stays bounded. The run stops when `−K > 10 · max(|W_ext|, E_kin,0) >
    /// 0`, naming the node whose share of K is the most negative.
    pub(super) fn check_kinetic(&self, n: usize, t: f64) -> Result<()> {
        let e = &self.energy;
        let k = e.kinetic;
        let scale = e.external_work.abs().max(e.initial_kinetic.abs());
        if !(scale > 0.0 && -k > 10.0 * scale) {
            return Ok(());
        }
        let mut worst = (0usize, f64::INFINITY);
        for nd in 0..self.q.len() {
            let mut kn = 0.0;
            for c in 0..6 {
                let i = 6 * nd + c;
                kn += 0.5 * self.mass[i] * self.v_half[nd][c] * self.v_new[nd][c];
            }
            if kn < worst.1 {
                worst = (nd, kn);
            }
        }
        Err(Error::Diverged {
            step: n,
            time: t,
            facet: None,
            node: Some(worst.0),
            message: format!(
                "kinetic energy ½V^(n-½)·M·V^(n+½) = {k:.4e} N·mm, below −10 × the energy put \
                 in ({scale:.4e} N·mm; internal work {:.4e} N·mm; most negative at node {}, \
                 {:.3e} N·mm): a growing mode, the time step {:.4e} s is above the stable limit \
                 (stable estimate {:.4e} s)",
                e.internal_work, worst.0, worst.1, self.dt, self.stable_dt
            ),
        })
    }

    /// The blow-up guard's error for node `nd` whose translation at `Q^{n+1}` exceeds the
    /// model's size (step `n`, time `t`, s).
    pub(super) fn moved_too_far(&self, n: usize, t: f64, nd: usize) -> Error {
        let (lim, dt) = (self.guard_length, self.dt);
        let u = self.q[nd];
        Error::Diverged {
            step: n,
            time: t,
            facet: None,
            node: Some(nd),
            message: format!(
                "node {nd} moved by ({:.3e}, {:.3e}, {:.3e}) mm, more than the specimen's \
                 size {lim:.4} mm (bounding-box diagonal): the run is unstable (time step \
                 {dt:.4e} s, stable estimate {:.4e} s)",
                u[0], u[1], u[2], self.stable_dt
            ),
        }
    }
}
