//! The leapfrog step of [`Explicit`] (formulation §7.1), one phase per function:
//!
//! 1. internal forces `F_int(Q^n)` and commit of the law states, current loads;
//! 2. before the first step only, the half-step start `V^{−½}` ([`Explicit::start_lumped`],
//!    [`Explicit::start_block`], and the tie bodies);
//! 3. the velocities `V^{n+½}` and reactions, per [`DofRole`]: lumped masses
//!    ([`Explicit::lumped_velocities`], with the tie bodies and the normal supports) or 6×6
//!    node blocks ([`Explicit::block_velocities`]);
//! 4. the work increments over `[t_{n−1}, t_n]` ([`Explicit::work_increments`]);
//! 5. the observer's `on_step`, then the position update `Q^{n+1} = Q^n + Δt V^{n+½}`
//!    ([`Explicit::advance`]).

use super::{DofRole, Explicit};
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::math::Vec6;
use crate::mechanics::{Model, Prescribed};
use crate::solver::observer::{Observer, StepContext};

impl Explicit {
    /// One leapfrog step from `Q^n` to `Q^{n+1}`; the observer's `on_step` is called with the
    /// state at step n. A non-finite force, velocity or traction stops with
    /// [`Error::Diverged`], and so does the blow-up guard
    /// ([`super::ExplicitOptions::blowup_guard`]: a node moved farther than the model's size,
    /// or a kinetic energy far below zero), naming the step, the time, the node and the
    /// quantity.
    pub fn step<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        observer: &mut O,
    ) -> Result<()> {
        let nn = self.q.len();
        if model.n_nodes() != nn {
            return Err(Error::Invalid(format!(
                "explicit: model has {} nodes, run has {nn}",
                model.n_nodes()
            )));
        }
        let (n, t, dt) = (self.step, self.time, self.dt);
        model.set_clock(n, t);
        model.internal_forces_committed(&self.q, &mut self.f_int)?;
        // Current loads; the reactions are added below.
        let cur = &mut self.g_cur;
        cur.iter_mut().for_each(|x| *x = 0.0);
        for l in &self.bcs.loads {
            cur[6 * l.node as usize + l.dof.index()] += l.force.value(t);
        }
        if !self.started && self.block_inv.is_some() {
            self.start_block();
        } else if !self.started {
            self.start_lumped();
            self.start_tie_bodies(t);
        }
        // New velocities, reactions, damping forces.
        let (ekin, bad) = if self.blocks.is_some() {
            self.block_velocities(t)
        } else {
            self.lumped_velocities(t)
        };
        if let Some(i) = bad {
            return Err(Error::Diverged {
                step: n,
                time: t,
                facet: None,
                node: Some(i / 6),
                message: format!("non-finite velocity of node {} DOF {}", i / 6, i % 6),
            });
        }
        self.work_increments(ekin);
        if self.opts.blowup_guard {
            self.check_kinetic(n, t)?;
        }
        let every = self.opts.energy_every.max(1);
        if n % every == 0 {
            (self.energy.elastic, self.energy.dissipated) = model.facet_energies();
        }
        self.started = true;
        {
            let ctx = StepContext {
                step: n,
                time: t,
                dt,
                mass_scaling: self.opts.mass_scaling,
                model,
                q: &self.q,
                v: &self.v_new,
                f_int: &self.f_int,
                reactions: &self.reactions,
                energy: &self.energy,
            };
            observer.on_step(&ctx);
        }
        self.advance(n, t)
    }

    /// Velocity `(D(t + Δt) − D(t))/Δt` (mm/s, rad/s) of the DOF of constraint `c` over the
    /// step from `t` (s): from the integral of a velocity history, or from the current DOF to
    /// the prescribed displacement.
    fn prescribed_velocity(&self, c: usize, t: f64) -> f64 {
        let con = &self.bcs.constraints[c];
        let q = self.q[con.node as usize][con.dof.index()];
        match &con.motion {
            Prescribed::Velocity(h) => (h.integral(t + self.dt) - h.integral(t)) / self.dt,
            Prescribed::Displacement(h) => (h.value(t + self.dt) - q) / self.dt,
        }
    }

    /// Half-step start on the free DOFs with lumped masses,
    /// `V^{−½} = V^0 − ½Δt (F_ext^0 − F_int^0)/m`.
    fn start_lumped(&mut self) {
        let dt = self.dt;
        for (i, &fi) in self.g_cur.iter().enumerate() {
            if self.roles[i] == DofRole::Free {
                let (a, b) = (i / 6, i % 6);
                let acc = (fi - self.f_int[a][b]) / self.mass[i];
                self.v_half[a][b] -= 0.5 * dt * acc;
            }
        }
    }

    /// Half-step start on the free DOFs with the 6×6 node blocks (restricted to the free DOFs).
    fn start_block(&mut self) {
        let dt = self.dt;
        let Some(inv) = self.block_inv.as_ref() else {
            return;
        };
        for (nd, ai) in inv.iter().enumerate() {
            let rhs = Vec6::from_fn(|c, _| {
                let i = 6 * nd + c;
                if self.roles[i] == DofRole::Free {
                    self.g_cur[i] - self.f_int[nd][c]
                } else {
                    0.0
                }
            });
            let acc = ai * rhs;
            for c in 0..6 {
                if self.roles[6 * nd + c] == DofRole::Free {
                    self.v_half[nd][c] -= 0.5 * dt * acc[c];
                }
            }
        }
    }

    /// Velocity update with lumped masses, DOF by DOF per [`DofRole`] (free: the leapfrog with
    /// damping; prescribed: the prescribed motion and its reaction; tied: from the tie bodies),
    /// then the tie bodies and the normal supports. Returns the kinetic energy
    /// `½ V^{n−½}·M V^{n+½}` (N·mm) and the first non-finite DOF.
    fn lumped_velocities(&mut self, t: f64) -> (f64, Option<usize>) {
        let dt = self.dt;
        let nn = self.q.len();
        for i in 0..6 * nn {
            let (a, b) = (i / 6, i % 6);
            let vm = self.v_half[a][b];
            let m = self.mass[i];
            let vp = match self.roles[i] {
                DofRole::Free => {
                    let d = self.damp[i] * m * vm;
                    self.d_cur[i] = d;
                    vm + dt * (self.g_cur[i] - self.f_int[a][b] - d) / m
                }
                DofRole::Tied => {
                    // Set from the tie body below.
                    self.d_cur[i] = 0.0;
                    continue;
                }
                DofRole::Prescribed(c) => {
                    let c = c as usize;
                    self.d_cur[i] = 0.0;
                    let vp = self.prescribed_velocity(c, t);
                    let r = m * (vp - vm) / dt + self.f_int[a][b] - self.g_cur[i];
                    self.reactions[c] = r;
                    self.g_cur[i] += r;
                    vp
                }
            };
            self.v_new[a][b] = vp;
        }
        for b in 0..self.ties.len() {
            self.tie_velocities(b, t);
        }
        self.support_velocities();
        let mut ekin = 0.0;
        let mut bad = None;
        for i in 0..6 * nn {
            let (a, b) = (i / 6, i % 6);
            let (vm, vp) = (self.v_half[a][b], self.v_new[a][b]);
            if bad.is_none() && !vp.is_finite() {
                bad = Some(i);
            }
            ekin += 0.5 * self.mass[i] * vm * vp;
        }
        for body in &self.ties {
            ekin += 0.5 * body.v_half.dot(&(body.added * body.v_new));
        }
        (ekin, bad)
    }

    /// Velocity update with the 6×6 node blocks: per node
    /// `M_ff ΔV_f = Δt (F_ext − F_int − D)_f − M_fc ΔV_c`, `ΔV_c` from the prescribed motion,
    /// reactions `R_c = (M ΔV)_c/Δt + F_int,c − F_ext,c`. Returns E_kin and the first
    /// non-finite DOF. (Rigid ties need lumped masses: no DOF is [`DofRole::Tied`] here.)
    fn block_velocities(&mut self, t: f64) -> (f64, Option<usize>) {
        let dt = self.dt;
        let nn = self.q.len();
        let mut ekin = 0.0;
        let mut bad = None;
        for nd in 0..nn {
            let (m, ai) = match (&self.blocks, &self.block_inv) {
                (Some(b), Some(i)) => (b[nd], i[nd]),
                _ => return (0.0, None),
            };
            let vm = self.v_half[nd];
            let mv = m * vm;
            let mut dv_c = Vec6::zeros();
            let mut r = Vec6::zeros();
            for c in 0..6 {
                let i = 6 * nd + c;
                match self.roles[i] {
                    DofRole::Free => {
                        let d = self.damp[i] * mv[c];
                        self.d_cur[i] = d;
                        r[c] = dt * (self.g_cur[i] - self.f_int[nd][c] - d);
                    }
                    DofRole::Prescribed(k) => {
                        self.d_cur[i] = 0.0;
                        dv_c[c] = self.prescribed_velocity(k as usize, t) - vm[c];
                    }
                    DofRole::Tied => self.d_cur[i] = 0.0,
                }
            }
            let coupling = m * dv_c;
            for c in 0..6 {
                if self.roles[6 * nd + c] == DofRole::Free {
                    r[c] -= coupling[c];
                } else {
                    r[c] = 0.0;
                }
            }
            let x = ai * r;
            let mut dv = dv_c;
            for c in 0..6 {
                if self.roles[6 * nd + c] == DofRole::Free {
                    dv[c] = x[c];
                }
            }
            let vp = vm + dv;
            let mdv = m * dv;
            for c in 0..6 {
                let i = 6 * nd + c;
                if let DofRole::Prescribed(k) = self.roles[i] {
                    let rc = mdv[c] / dt + self.f_int[nd][c] - self.g_cur[i];
                    self.reactions[k as usize] = rc;
                    self.g_cur[i] += rc;
                }
                if bad.is_none() && !vp[c].is_finite() {
                    bad = Some(i);
                }
            }
            self.v_new[nd] = vp;
            ekin += 0.5 * vm.dot(&(m * vp));
        }
        (ekin, bad)
    }

    /// Work increments over `[t_{n−1}, t_n]` with `ΔQ = Δt V^{n−½}` (trapezoidal: internal,
    /// external with the reactions, damping; nodes and tie bodies) from the second step on,
    /// the initial kinetic energy at the first; the kinetic energy `ekin` (N·mm) of step n.
    fn work_increments(&mut self, ekin: f64) {
        let dt = self.dt;
        let nn = self.q.len();
        if self.started {
            let (mut wi, mut we, mut wd) = (0.0, 0.0, 0.0);
            for i in 0..6 * nn {
                let (a, b) = (i / 6, i % 6);
                let dq = dt * self.v_half[a][b];
                wi += 0.5 * (self.f_int_prev[a][b] + self.f_int[a][b]) * dq;
                we += 0.5 * (self.g_prev[i] + self.g_cur[i]) * dq;
                wd += 0.5 * (self.d_prev[i] + self.d_cur[i]) * dq;
            }
            for body in &self.ties {
                let dq = body.v_half * dt;
                we += 0.5 * (body.g_prev + body.g_cur).dot(&dq);
                wd += 0.5 * (body.d_prev + body.d_cur).dot(&dq);
            }
            self.energy.internal_work += wi;
            self.energy.external_work += we;
            self.energy.damping_work += wd;
        } else {
            self.energy.initial_kinetic = ekin;
        }
        self.energy.kinetic = ekin;
    }

    /// Position update `Q^{n+1} = Q^n + Δt V^{n+½}` of the nodes (with the blow-up guard on
    /// the translations) and the tie bodies, and the swaps that make step n the previous one
    /// (`Q^n` is kept in `q_prev` for the observers' context of the last step,
    /// [`Explicit::last_step_context`]).
    fn advance(&mut self, n: usize, t: f64) -> Result<()> {
        let dt = self.dt;
        let lim = self.guard_length;
        let mut far = None;
        let q_prev = self.q_prev.iter_mut().zip(&self.q).zip(&self.v_new);
        for (nd, ((qn, qa), va)) in q_prev.enumerate() {
            *qn = qa + va * dt;
            if far.is_none() && (qn[0].abs() > lim || qn[1].abs() > lim || qn[2].abs() > lim) {
                far = Some(nd);
            }
        }
        std::mem::swap(&mut self.q, &mut self.q_prev);
        if let Some(nd) = far {
            return Err(self.moved_too_far(n, t, nd));
        }
        std::mem::swap(&mut self.v_half, &mut self.v_new);
        std::mem::swap(&mut self.f_int_prev, &mut self.f_int);
        std::mem::swap(&mut self.g_prev, &mut self.g_cur);
        std::mem::swap(&mut self.d_prev, &mut self.d_cur);
        for body in &mut self.ties {
            body.q += body.v_new * dt;
            std::mem::swap(&mut body.v_half, &mut body.v_new);
            std::mem::swap(&mut body.g_prev, &mut body.g_cur);
            std::mem::swap(&mut body.d_prev, &mut body.d_cur);
        }
        self.step += 1;
        self.time = self.step as f64 * dt;
        Ok(())
    }
}
