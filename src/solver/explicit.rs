//! Explicit central-difference (leapfrog) dynamics on lumped masses (formulation §7.1).
//!
//! ```text
//! F_int^n = F_int(Q^n)                           (facet strains, law, gather: §4–5)
//! free DOF i:        V_i^{n+½} = V_i^{n−½} + Δt (F_ext,i^n − F_int,i^n − c_i m_i V_i^{n−½}) / m_i
//! constrained DOF i: V_i^{n+½} = (D_i(t_{n+1}) − D_i(t_n))/Δt   (prescribed motion D_i)
//!                    R_i^n     = m_i (V_i^{n+½} − V_i^{n−½})/Δt + F_int,i^n − F_ext,i^n
//! Q^{n+1} = Q^n + Δt V^{n+½}
//! ```
//!
//! `m_i` are the lumped masses `diag(M)` of §5.2 (times the mass-scaling factor), `c_i` the
//! mass-proportional damping coefficient of translations or rotations (1/s). The run starts with
//! `V^{−½} = v_0 − ½Δt M⁻¹(F_ext^0 − F_int^0)` on the free DOFs, so that `V^{½}` is the
//! second-order start. The law states are committed at every step.

use super::energy::Energy;
use super::observer::{Observer, StepContext};
use super::timestep::stable_time_step;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat6, Vec6};
use crate::mechanics::{BoundaryConditions, Model, Prescribed};

/// The mass matrix of the explicit integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum MassKind {
    /// Lumped `diag(M)` (Chrono, JAX-LDPM; the default).
    #[default]
    Lumped,
    /// The full 6×6 node blocks of §5.2 (with the first-moment coupling), from
    /// [`crate::mechanics::Masses::block`]; each step solves one 6×6 system per node.
    Block,
}

/// Options of the explicit solver; `Default` gives an undamped run at 0.85 × the Gershgorin
/// stable step without mass scaling.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExplicitOptions {
    /// Time step, s; `None` = `safety` × the stable estimate of
    /// [`super::timestep::stable_time_step`] (computed with the scaled masses).
    pub dt: Option<f64>,
    /// Safety factor on the stable estimate, in (0, 1]; default 0.85 (§7.1: 0.8–0.9).
    pub safety: f64,
    /// Mass-proportional damping coefficient of translations, 1/s (default 0).
    pub damping_translation: f64,
    /// Mass-proportional damping coefficient of rotations, 1/s (default 0).
    pub damping_rotation: f64,
    /// Uniform mass-scaling factor s ≥ 1 (masses × s, stable step × √s; default 1 = none).
    pub mass_scaling: f64,
    /// Which mass matrix the integrator uses (default lumped, §7.1).
    pub mass: MassKind,
    /// Interval in steps at which the facet energies (elastic, dissipated) are updated; the
    /// works and the kinetic energy are accumulated at every step regardless (default 1).
    pub energy_every: usize,
}

impl Default for ExplicitOptions {
    fn default() -> Self {
        ExplicitOptions {
            dt: None,
            safety: 0.85,
            damping_translation: 0.0,
            damping_rotation: 0.0,
            mass_scaling: 1.0,
            mass: MassKind::Lumped,
            energy_every: 1,
        }
    }
}

impl ExplicitOptions {
    /// Checks every field, naming the offending one.
    pub fn validate(&self) -> Result<()> {
        if let Some(dt) = self.dt {
            check_positive("dt", dt)?;
        }
        check_range("safety", self.safety, f64::MIN_POSITIVE, 1.0)?;
        check_non_negative("damping_translation", self.damping_translation)?;
        check_non_negative("damping_rotation", self.damping_rotation)?;
        if !(self.mass_scaling.is_finite() && self.mass_scaling >= 1.0) {
            return Err(Error::param(
                "mass_scaling",
                self.mass_scaling,
                "must be finite and >= 1",
            ));
        }
        Ok(())
    }
}

/// What a finished run reports.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExplicitSummary {
    /// Steps taken in total.
    pub steps: usize,
    /// Time reached, s.
    pub time: f64,
    /// Time step used, s.
    pub dt: f64,
    /// Stable estimate (Gershgorin, with the scaled masses, without the safety factor), s.
    pub stable_dt: f64,
    /// Uniform mass-scaling factor used.
    pub mass_scaling: f64,
    /// Energies at the end.
    pub energy: Energy,
}

/// The state of an explicit run (positions, velocities, forces, energies); drive it with
/// [`Explicit::step`] or [`Explicit::run`]. Serialisable: see [`Explicit::checkpoint`].
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Explicit {
    opts: ExplicitOptions,
    bcs: BoundaryConditions,
    dt: f64,
    stable_dt: f64,
    /// Lumped masses (scaled), per DOF.
    mass: Vec<f64>,
    /// Full 6×6 node masses (scaled) when [`MassKind::Block`] is used.
    blocks: Option<Vec<Mat6>>,
    /// Inverses of the blocks restricted to the free DOFs (identity on constrained ones).
    block_inv: Option<Vec<Mat6>>,
    /// Damping coefficient per DOF (0 on constrained DOFs), 1/s.
    damp: Vec<f64>,
    /// Index of the constraint of each DOF, `usize::MAX` if free.
    constraint_of: Vec<usize>,
    q: Vec<Vec6>,
    v_half: Vec<Vec6>,
    v_new: Vec<Vec6>,
    f_int: Vec<Vec6>,
    f_int_prev: Vec<Vec6>,
    /// External loads plus reactions per DOF, previous and current step.
    g_prev: Vec<f64>,
    g_cur: Vec<f64>,
    /// Damping forces per DOF, previous and current step.
    d_prev: Vec<f64>,
    d_cur: Vec<f64>,
    reactions: Vec<f64>,
    energy: Energy,
    step: usize,
    time: f64,
    started: bool,
}

impl Explicit {
    /// Prepares a run: validates options and boundary conditions, applies the mass scaling to
    /// the model's masses (once), and fixes the time step. The run starts at rest in the
    /// initial configuration unless [`Explicit::set_initial`] is called before the first step.
    pub fn new<L: FacetLaw>(
        model: &mut Model<L>,
        bcs: BoundaryConditions,
        opts: ExplicitOptions,
    ) -> Result<Self> {
        opts.validate()?;
        let nn = model.n_nodes();
        bcs.validate(nn)?;
        if opts.mass_scaling != 1.0 {
            model.scale_masses(opts.mass_scaling)?;
        }
        let (blocks, mass_diag, mu_min) = match opts.mass {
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
        };
        // λ_max(K, M) ≤ λ_max(K, D)/μ_min with D = diag(M), M ⪰ μ_min D.
        let stable_dt = match &mass_diag {
            None => stable_time_step(model, 1.0)?,
            Some(d) => {
                let w = super::timestep::gershgorin_omega_max_with(model, d);
                if w > 0.0 {
                    2.0 * mu_min.sqrt() / w
                } else {
                    f64::INFINITY
                }
            }
        };
        let dt = match opts.dt {
            Some(dt) => dt,
            None if stable_dt.is_finite() => opts.safety * stable_dt,
            None => {
                return Err(Error::Invalid(
                    "explicit: the model has no stiffness; give ExplicitOptions::dt".into(),
                ))
            }
        };
        let mass: Vec<f64> = match mass_diag {
            Some(d) => d,
            None => model
                .masses()
                .lumped
                .iter()
                .flat_map(|m| m.iter().copied().collect::<Vec<_>>())
                .collect(),
        };
        let mut constraint_of = vec![usize::MAX; 6 * nn];
        for (i, c) in bcs.constraints.iter().enumerate() {
            constraint_of[6 * c.node as usize + c.dof.index()] = i;
        }
        let damp: Vec<f64> = (0..6 * nn)
            .map(|i| {
                if constraint_of[i] != usize::MAX {
                    0.0
                } else if i % 6 < 3 {
                    opts.damping_translation
                } else {
                    opts.damping_rotation
                }
            })
            .collect();
        // Per node: the block with constrained rows/columns replaced by the identity, inverted.
        let block_inv = match &blocks {
            None => None,
            Some(b) => {
                let mut inv = Vec::with_capacity(nn);
                for (n, m) in b.iter().enumerate() {
                    let mut a = *m;
                    for c in 0..6 {
                        if constraint_of[6 * n + c] != usize::MAX {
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
                Some(inv)
            }
        };
        let nc = bcs.constraints.len();
        Ok(Explicit {
            blocks,
            block_inv,
            opts,
            bcs,
            dt,
            stable_dt,
            mass,
            damp,
            constraint_of,
            q: vec![Vec6::zeros(); nn],
            v_half: vec![Vec6::zeros(); nn],
            v_new: vec![Vec6::zeros(); nn],
            f_int: vec![Vec6::zeros(); nn],
            f_int_prev: vec![Vec6::zeros(); nn],
            g_prev: vec![0.0; 6 * nn],
            g_cur: vec![0.0; 6 * nn],
            d_prev: vec![0.0; 6 * nn],
            d_cur: vec![0.0; 6 * nn],
            reactions: vec![0.0; nc],
            energy: Energy::default(),
            step: 0,
            time: 0.0,
            started: false,
        })
    }

    /// Sets the initial DOFs `q0` (mm, rad) and velocities `v0` (mm/s, rad/s) per node. Only
    /// before the first step.
    pub fn set_initial(&mut self, q0: Vec<Vec6>, v0: Vec<Vec6>) -> Result<()> {
        if self.started {
            return Err(Error::Invalid(
                "set_initial: the run has already started".into(),
            ));
        }
        let nn = self.q.len();
        if q0.len() != nn || v0.len() != nn {
            return Err(Error::Invalid(format!(
                "set_initial: {} and {} blocks for {nn} nodes",
                q0.len(),
                v0.len()
            )));
        }
        if q0
            .iter()
            .chain(&v0)
            .any(|v| !v.iter().all(|x| x.is_finite()))
        {
            return Err(Error::Invalid(
                "set_initial: non-finite initial value".into(),
            ));
        }
        self.q = q0;
        self.v_half = v0;
        Ok(())
    }

    /// Time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Stable estimate (Gershgorin bound, scaled masses, no safety factor), s.
    pub fn stable_dt(&self) -> f64 {
        self.stable_dt
    }

    /// Uniform mass-scaling factor applied to the model.
    pub fn mass_scaling(&self) -> f64 {
        self.opts.mass_scaling
    }

    /// Current time t_n, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Current DOFs `Q^n` per node.
    pub fn q(&self) -> &[Vec6] {
        &self.q
    }

    /// Last velocities `V^{n−½}` per node.
    pub fn velocities(&self) -> &[Vec6] {
        &self.v_half
    }

    /// Reactions of the constraints at the last step (N, N·mm), in constraint order.
    pub fn reactions(&self) -> &[f64] {
        &self.reactions
    }

    /// Energies up to the last step.
    pub fn energy(&self) -> &Energy {
        &self.energy
    }

    /// The boundary conditions.
    pub fn boundary_conditions(&self) -> &BoundaryConditions {
        &self.bcs
    }

    fn prescribed_velocity(&self, c: usize, t: f64) -> f64 {
        let con = &self.bcs.constraints[c];
        let q = self.q[con.node as usize][con.dof.index()];
        match &con.motion {
            Prescribed::Velocity(h) => (h.integral(t + self.dt) - h.integral(t)) / self.dt,
            Prescribed::Displacement(h) => (h.value(t + self.dt) - q) / self.dt,
        }
    }

    /// Velocity update with the 6×6 node blocks: per node
    /// `M_ff ΔV_f = Δt (F_ext − F_int − D)_f − M_fc ΔV_c`, `ΔV_c` from the prescribed motion,
    /// reactions `R_c = (M ΔV)_c/Δt + F_int,c − F_ext,c`. Returns E_kin and the first
    /// non-finite DOF.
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
                let k = self.constraint_of[i];
                if k == usize::MAX {
                    let d = self.damp[i] * mv[c];
                    self.d_cur[i] = d;
                    r[c] = dt * (self.g_cur[i] - self.f_int[nd][c] - d);
                } else {
                    self.d_cur[i] = 0.0;
                    dv_c[c] = self.prescribed_velocity(k, t) - vm[c];
                }
            }
            let coupling = m * dv_c;
            for c in 0..6 {
                if self.constraint_of[6 * nd + c] == usize::MAX {
                    r[c] -= coupling[c];
                } else {
                    r[c] = 0.0;
                }
            }
            let x = ai * r;
            let mut dv = dv_c;
            for c in 0..6 {
                if self.constraint_of[6 * nd + c] == usize::MAX {
                    dv[c] = x[c];
                }
            }
            let vp = vm + dv;
            let mdv = m * dv;
            for c in 0..6 {
                let i = 6 * nd + c;
                let k = self.constraint_of[i];
                if k != usize::MAX {
                    let rc = mdv[c] / dt + self.f_int[nd][c] - self.g_cur[i];
                    self.reactions[k] = rc;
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

    /// One leapfrog step from `Q^n` to `Q^{n+1}`; the observer's `on_step` is called with the
    /// state at step n. A non-finite force, velocity or traction stops with
    /// [`Error::Diverged`].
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
        model.internal_forces(&self.q, &mut self.f_int)?;
        model.commit();
        // Current loads; the reactions are added below.
        let cur = &mut self.g_cur;
        cur.iter_mut().for_each(|x| *x = 0.0);
        for l in &self.bcs.loads {
            cur[6 * l.node as usize + l.dof.index()] += l.force.value(t);
        }
        if !self.started && self.block_inv.is_some() {
            let inv = self.block_inv.as_ref().unwrap_or_else(|| unreachable!());
            for (nd, ai) in inv.iter().enumerate() {
                let rhs = Vec6::from_fn(|c, _| {
                    let i = 6 * nd + c;
                    if self.constraint_of[i] == usize::MAX {
                        cur[i] - self.f_int[nd][c]
                    } else {
                        0.0
                    }
                });
                let acc = ai * rhs;
                for c in 0..6 {
                    if self.constraint_of[6 * nd + c] == usize::MAX {
                        self.v_half[nd][c] -= 0.5 * dt * acc[c];
                    }
                }
            }
        } else if !self.started {
            // Half-step start on the free DOFs.
            for (i, &fi) in cur.iter().enumerate() {
                if self.constraint_of[i] == usize::MAX {
                    let (a, b) = (i / 6, i % 6);
                    let acc = (fi - self.f_int[a][b]) / self.mass[i];
                    self.v_half[a][b] -= 0.5 * dt * acc;
                }
            }
        }
        // New velocities, reactions, damping forces.
        let mut ekin = 0.0;
        let mut bad = None;
        if self.blocks.is_some() {
            (ekin, bad) = self.block_velocities(t);
        } else {
            for i in 0..6 * nn {
                let (a, b) = (i / 6, i % 6);
                let vm = self.v_half[a][b];
                let m = self.mass[i];
                let c = self.constraint_of[i];
                let vp;
                if c == usize::MAX {
                    let d = self.damp[i] * m * vm;
                    self.d_cur[i] = d;
                    vp = vm + dt * (self.g_cur[i] - self.f_int[a][b] - d) / m;
                } else {
                    self.d_cur[i] = 0.0;
                    vp = self.prescribed_velocity(c, t);
                    let r = m * (vp - vm) / dt + self.f_int[a][b] - self.g_cur[i];
                    self.reactions[c] = r;
                    self.g_cur[i] += r;
                }
                if bad.is_none() && !vp.is_finite() {
                    bad = Some(i);
                }
                self.v_new[a][b] = vp;
                ekin += 0.5 * m * vm * vp;
            }
        }
        if let Some(i) = bad {
            return Err(Error::Diverged {
                step: n,
                time: t,
                facet: usize::MAX,
                message: format!("non-finite velocity of node {} DOF {}", i / 6, i % 6),
            });
        }
        // Work increments over [t_{n−1}, t_n], ΔQ = Δt V^{n−½}.
        if self.started {
            let (mut wi, mut we, mut wd) = (0.0, 0.0, 0.0);
            for i in 0..6 * nn {
                let (a, b) = (i / 6, i % 6);
                let dq = dt * self.v_half[a][b];
                wi += 0.5 * (self.f_int_prev[a][b] + self.f_int[a][b]) * dq;
                we += 0.5 * (self.g_prev[i] + self.g_cur[i]) * dq;
                wd += 0.5 * (self.d_prev[i] + self.d_cur[i]) * dq;
            }
            self.energy.internal_work += wi;
            self.energy.external_work += we;
            self.energy.damping_work += wd;
        } else {
            self.energy.initial_kinetic = ekin;
        }
        self.energy.kinetic = ekin;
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
        for (qa, va) in self.q.iter_mut().zip(&self.v_new) {
            *qa += va * dt;
        }
        std::mem::swap(&mut self.v_half, &mut self.v_new);
        std::mem::swap(&mut self.f_int_prev, &mut self.f_int);
        std::mem::swap(&mut self.g_prev, &mut self.g_cur);
        std::mem::swap(&mut self.d_prev, &mut self.d_cur);
        self.step += 1;
        self.time = self.step as f64 * dt;
        Ok(())
    }

    /// Runs `n_steps` steps (or until the observer asks to stop), calling `on_start` and
    /// `on_finish`.
    pub fn run<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        n_steps: usize,
        observer: &mut O,
    ) -> Result<ExplicitSummary> {
        self.notify(model, observer, |o, c| o.on_start(c));
        for _ in 0..n_steps {
            let mut probe = StopProbe {
                inner: &mut *observer,
                stop: false,
            };
            self.step(model, &mut probe)?;
            if probe.stop {
                break;
            }
        }
        self.notify(model, observer, |o, c| o.on_finish(c));
        Ok(self.summary())
    }

    /// Runs until time `t_end` (s) is reached (or the observer stops the run).
    pub fn run_until<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        t_end: f64,
        observer: &mut O,
    ) -> Result<ExplicitSummary> {
        if !t_end.is_finite() {
            return Err(Error::param("t_end", t_end, "must be finite"));
        }
        let remaining = ((t_end - self.time) / self.dt).ceil().max(0.0) as usize;
        self.run(model, remaining, observer)
    }

    /// Summary of the run so far.
    pub fn summary(&self) -> ExplicitSummary {
        ExplicitSummary {
            steps: self.step,
            time: self.time,
            dt: self.dt,
            stable_dt: self.stable_dt,
            mass_scaling: self.opts.mass_scaling,
            energy: self.energy,
        }
    }

    fn notify<L: FacetLaw, O: Observer<L>>(
        &self,
        model: &Model<L>,
        observer: &mut O,
        f: impl FnOnce(&mut O, &StepContext<'_, L>),
    ) {
        let ctx = StepContext {
            step: self.step,
            time: self.time,
            dt: self.dt,
            mass_scaling: self.opts.mass_scaling,
            model,
            q: &self.q,
            v: &self.v_half,
            f_int: &self.f_int_prev,
            reactions: &self.reactions,
            energy: &self.energy,
        };
        f(observer, &ctx);
    }
}

/// A restart point of an explicit run: the solver state and the model's committed history.
/// A run restored from it ([`Explicit::restore`]) continues bit for bit like the uninterrupted
/// run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: serde::Serialize + serde::de::DeserializeOwned")]
pub struct ExplicitCheckpoint<S> {
    /// Solver state (DOFs, velocities, forces of the last step, energies, options, BCs).
    pub solver: Explicit,
    /// Committed law state of every facet.
    pub states: Vec<S>,
    /// Committed strains of every facet.
    pub strains: Vec<[f64; 3]>,
    /// The model's accumulated facet internal work, N·mm.
    pub internal_work: f64,
}

impl Explicit {
    /// Captures a restart point (between steps).
    pub fn checkpoint<L: FacetLaw>(
        &self,
        model: &Model<L>,
    ) -> Result<ExplicitCheckpoint<L::State>> {
        if model.has_trial() {
            return Err(Error::Invalid(
                "checkpoint: the model has an uncommitted trial state".into(),
            ));
        }
        Ok(ExplicitCheckpoint {
            solver: self.clone(),
            states: model.committed_states().to_vec(),
            strains: model.committed_strains().to_vec(),
            internal_work: model.internal_work(),
        })
    }

    /// Restores a run from a checkpoint into `model`, a model built like the original one
    /// (its masses either unscaled, then the checkpoint's mass scaling is applied, or already
    /// scaled). Errors if the sizes or masses do not match.
    pub fn restore<L: FacetLaw>(
        model: &mut Model<L>,
        ckpt: ExplicitCheckpoint<L::State>,
    ) -> Result<Explicit> {
        let solver = ckpt.solver;
        if model.n_nodes() != solver.q.len() || solver.mass.len() != 6 * model.n_nodes() {
            return Err(Error::Invalid(format!(
                "restore: checkpoint has {} nodes, model {}",
                solver.q.len(),
                model.n_nodes()
            )));
        }
        let s = solver.opts.mass_scaling;
        let m: Vec<f64> = model
            .masses()
            .lumped
            .iter()
            .flat_map(|v| v.iter().copied().collect::<Vec<_>>())
            .collect();
        let same = |f: f64| {
            m.iter()
                .zip(&solver.mass)
                .all(|(a, b)| (a * f - b).abs() <= 1e-12 * b.abs())
        };
        if s != 1.0 && same(s) {
            model.scale_masses(s)?;
        } else if !same(1.0) {
            return Err(Error::Invalid(
                "restore: the model's masses do not match the checkpoint".into(),
            ));
        }
        model.restore_history(ckpt.states, ckpt.strains, ckpt.internal_work)?;
        Ok(solver)
    }
}

/// Forwards `on_step` and records `should_stop`.
struct StopProbe<'o, O> {
    inner: &'o mut O,
    stop: bool,
}

impl<L: FacetLaw, O: Observer<L>> Observer<L> for StopProbe<'_, O> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.inner.on_step(ctx);
        self.stop = self.inner.should_stop(ctx);
    }
}
