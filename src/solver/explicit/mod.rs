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
//! `m_i` are the lumped masses `diag(M)` of §5.2 (times the uniform mass-scaling factor and any
//! selective node factor), `c_i` the mass-proportional damping coefficient of translations or
//! rotations (1/s). The run starts with
//! `V^{−½} = v_0 − ½Δt M⁻¹(F_ext^0 − F_int^0)` on the free DOFs, so that `V^{½}` is the
//! second-order start. The law states are committed at every step.
//!
//! Rigid ties ([`crate::mechanics::RigidTie`]) are integrated as reference bodies with the
//! generalized mass `Σ m t tᵀ (+ added)` of their tied components, and the tied components are
//! set from the body; normal supports ([`crate::mechanics::NormalSupport`]) project the
//! velocities of their nodes in the mass metric (see docs/solver.md, "Constraints between DOFs").
//!
//! The module is split by concern (docs/architecture.md):
//!
//! - this file: [`Explicit`], its options, its construction and public API, `run`;
//! - `step`: the leapfrog step, with each integrator variant (half-step start, velocity
//!   update of the lumped or block masses per `DofRole`, work increments, position update);
//! - `ties`: the reference bodies of the rigid ties;
//! - `supports`: the normal supports;
//! - `mass`: the block masses and the selective mass scaling;
//! - `checkpoint`: checkpoints, restore and [`resume_from`];
//! - `guard`: the fixed-step check, the blow-up guard and [`step_count`].

use super::energy::Energy;
use super::observer::{Observer, StepContext};
use super::timestep::stable_time_step;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat6, Vec6};
use crate::mechanics::{BoundaryConditions, Model};

mod checkpoint;
mod guard;
mod mass;
mod step;
mod supports;
mod ties;

pub use checkpoint::{pending_observer_state, resume_from, ExplicitCheckpoint, CHECKPOINT_FORMAT};
pub use guard::{step_count, MAX_STEPS};

use checkpoint::{parse_checkpoint, RESUME};
use guard::check_fixed_step;
use mass::{block_inverses, block_masses, selective_scaling, Selective};
use supports::{build_supports, SupportNode};
use ties::{build_ties, tie_spring_omega_sq, TieBody};

/// What the integrator does with one node DOF.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum DofRole {
    /// Integrated from the forces (loads, internal forces, damping).
    Free,
    /// Follows the prescribed motion of constraint `c` (index in
    /// [`BoundaryConditions::constraints`]); its reaction is reported.
    Prescribed(u32),
    /// Set from the body of a rigid tie.
    Tied,
}

/// The role of every DOF `6·node + c` from the constraints (a later constraint of the same DOF
/// wins); the ties mark theirs in [`build_ties`].
fn dof_roles(bcs: &BoundaryConditions, nn: usize) -> Result<Vec<DofRole>> {
    let mut roles = vec![DofRole::Free; 6 * nn];
    for (i, c) in bcs.constraints.iter().enumerate() {
        let k = u32::try_from(i).map_err(|_| {
            Error::Invalid(format!(
                "explicit: {} constraints, at most {} are supported",
                bcs.constraints.len(),
                u32::MAX
            ))
        })?;
        roles[6 * c.node as usize + c.dof.index()] = DofRole::Prescribed(k);
    }
    Ok(roles)
}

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
    /// Target time step of selective (nodal) mass scaling, s (finite > 0; default `None` =
    /// none). The lumped mass and, in the same ratio, the rotational inertias of exactly those
    /// nodes whose Gershgorin row bound needs it are raised so that `safety · 2/ω_max ≥
    /// target` (per DOF `m_a ≥ r_a (target/(2·safety))²`, with the springs of rigid ties
    /// taken into account); every other node keeps its mass. Applied after the uniform
    /// [`Self::mass_scaling`], on the uniformly scaled masses. Lumped masses only
    /// ([`MassKind::Block`] is refused). See docs/solver.md, "Selective mass scaling".
    #[serde(default)]
    pub target_time_step: Option<f64>,
    /// What a fixed [`Self::dt`] above the stable estimate gets (default
    /// [`StepCheck::Critical`]: refused only when it is above the model's critical step).
    #[serde(default)]
    pub step_check: StepCheck,
    /// The blow-up guard checked at every step (default on; see [`Explicit::step`]): a
    /// non-finite velocity, a translation larger than the diagonal of the model's bounding box,
    /// or a leapfrog kinetic energy `½ V^{n−½}·M V^{n+½}` below −10 × the energy put in
    /// (`max(|W_ext|, E_kin,0)`) stops the run with [`Error::Diverged`]. Off, only non-finite
    /// velocities stop it.
    #[serde(default = "guard_default")]
    pub blowup_guard: bool,
}

fn guard_default() -> bool {
    true
}

/// What [`Explicit::new`] does with a fixed time step above the stable estimate
/// `2/ω_max` (Gershgorin, formulation §7.1) — the estimate is an upper bound on ω_max, so a
/// step above it may still be stable.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum StepCheck {
    /// Refuse it when it is also above the critical step `2/ω_max` with ω_max from power
    /// iteration on the unconstrained lumped-mass model
    /// ([`super::timestep::power_omega_max`]): the run would be unstable. Prescribed DOFs
    /// only lower ω_max, so the check holds with them; rigid ties and normal supports can
    /// lower it much more (a tie of every node leaves only its spring), so with them nothing
    /// is refused and the run is left to the blow-up guard. With [`MassKind::Block`] the
    /// Gershgorin estimate is the limit.
    #[default]
    Critical,
    /// Refuse any fixed step above the stable estimate (what `ldpm run` does unless
    /// `[solver] force_time_step = true`).
    Estimate,
    /// No check at construction (the run is still watched by
    /// [`ExplicitOptions::blowup_guard`]).
    Off,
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
            target_time_step: None,
            step_check: StepCheck::Critical,
            blowup_guard: true,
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
        if let Some(t) = self.target_time_step {
            check_positive("target_time_step", t)?;
        }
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
    /// Target time step of the selective mass scaling, s (`None` = none).
    #[serde(default)]
    pub target_time_step: Option<f64>,
    /// Translational mass added by the selective mass scaling, t (one mass per node, not per
    /// DOF; 0 without it).
    #[serde(default)]
    pub added_mass: f64,
    /// [`Self::added_mass`] over the model's total translational mass before the selective
    /// scaling (node masses plus the rigid ties' added masses, both after the uniform scaling).
    #[serde(default)]
    pub added_mass_fraction: f64,
    /// Number of nodes whose mass the selective scaling raised.
    #[serde(default)]
    pub scaled_nodes: usize,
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
    /// Role of each DOF `6·node + c` in the step.
    roles: Vec<DofRole>,
    /// DOFs `Q^n` per node (`Q^{n+1}` once step n is done).
    q: Vec<Vec6>,
    /// DOFs `Q^{n−1}` of the last step taken (the `q` of its observer context).
    q_prev: Vec<Vec6>,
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
    /// The selective mass scaling applied to the model.
    #[serde(default)]
    selective: Selective,
    /// Rigid-tie bodies, in the order of [`BoundaryConditions::ties`].
    #[serde(default)]
    ties: Vec<TieBody>,
    /// Normal supports grouped per node (ascending node id).
    #[serde(default)]
    supports: Vec<SupportNode>,
    energy: Energy,
    step: usize,
    time: f64,
    started: bool,
    /// Translations larger than this stop the run (blow-up guard), mm: the diagonal of the
    /// model's bounding box (infinite when the guard is off).
    #[serde(default = "infinite")]
    guard_length: f64,
}

fn infinite() -> f64 {
    f64::INFINITY
}

impl Explicit {
    /// Prepares a run: validates options and boundary conditions, applies the mass scaling to
    /// the model's masses (once: the uniform factor, then the selective node factors of
    /// [`ExplicitOptions::target_time_step`]), and fixes the time step. The run starts at rest in the
    /// initial configuration unless [`Explicit::set_initial`] is called before the first step.
    ///
    /// Mass scaling is never compounded: on a model whose masses are already scaled
    /// ([`Model::masses_scaled`], e.g. by an earlier `Explicit::new`), options asking for a
    /// uniform factor other than 1 or a selective target are refused with an [`Error`]; with
    /// `mass_scaling = 1` and no target, the run uses the model's (scaled) masses as they are
    /// (e.g. the second phase of a test continuing the first one on the same model).
    pub fn new<L: FacetLaw>(
        model: &mut Model<L>,
        bcs: BoundaryConditions,
        opts: ExplicitOptions,
    ) -> Result<Self> {
        opts.validate()?;
        let nn = model.n_nodes();
        bcs.validate(nn)?;
        if model.masses_scaled() && (opts.mass_scaling != 1.0 || opts.target_time_step.is_some()) {
            return Err(Error::Invalid(format!(
                "explicit: the model's masses are already scaled (by an earlier Explicit::new \
                 or Model::scale_masses); mass_scaling = {} and target_time_step = {:?} would \
                 scale them again: build a fresh model, or pass mass_scaling = 1 and no \
                 target_time_step to run on the scaled masses as they are",
                opts.mass_scaling, opts.target_time_step
            )));
        }
        if opts.mass_scaling != 1.0 {
            model.scale_masses(opts.mass_scaling)?;
        }
        let selective = match opts.target_time_step {
            None => Selective::default(),
            Some(target) if opts.mass == MassKind::Block => {
                return Err(Error::param(
                    "target_time_step",
                    target,
                    "selective mass scaling needs MassKind::Lumped (the 6×6 block-mass step \
                     bound is not implemented for it)",
                ))
            }
            Some(target) => selective_scaling(model, &bcs, &opts, target)?,
        };
        let (blocks, mass_diag, mu_min) = block_masses(model, opts.mass)?;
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
            None => model.masses().lumped_dofs(),
        };
        let mut roles = dof_roles(&bcs, nn)?;
        if opts.mass == MassKind::Block && !(bcs.ties.is_empty() && bcs.supports.is_empty()) {
            return Err(Error::param(
                "mass",
                "Block",
                "rigid ties and normal supports need MassKind::Lumped",
            ));
        }
        let ties = build_ties(model, &bcs, &mass, &opts, &mut roles)?;
        let supports = build_supports(&bcs, &mass, &roles)?;
        // A tie is a linear constraint: on the tied subspace the Rayleigh quotient of (K, M)
        // cannot exceed its unconstrained maximum, so the lattice bound stays valid; only the
        // springs to ground add stiffness (ω² ≤ ω_lattice² + max ω_spring²).
        let w_spring2 = tie_spring_omega_sq(&ties);
        let (stable_dt, dt) = if w_spring2 > 0.0 {
            let w_l = if stable_dt.is_finite() {
                2.0 / stable_dt
            } else {
                0.0
            };
            let s = 2.0 / (w_l * w_l + w_spring2).sqrt();
            (s, opts.dt.unwrap_or(opts.safety * s))
        } else {
            (stable_dt, dt)
        };
        if let Some(dt) = opts.dt.filter(|&dt| dt > stable_dt) {
            let constrained = !(bcs.ties.is_empty() && bcs.supports.is_empty());
            check_fixed_step(model, &opts, dt, stable_dt, w_spring2, constrained)?;
        }
        let guard_length = if opts.blowup_guard {
            let (lo, hi) = crate::math::bounding_box(model.positions());
            (hi - lo).norm()
        } else {
            f64::INFINITY
        };
        let damp: Vec<f64> = (0..6 * nn)
            .map(|i| {
                if roles[i] != DofRole::Free {
                    0.0
                } else if i % 6 < 3 {
                    opts.damping_translation
                } else {
                    opts.damping_rotation
                }
            })
            .collect();
        let block_inv = block_inverses(blocks.as_deref(), &roles)?;
        let nc = bcs.n_reactions();
        Ok(Explicit {
            blocks,
            block_inv,
            opts,
            bcs,
            dt,
            stable_dt,
            mass,
            damp,
            roles,
            q: vec![Vec6::zeros(); nn],
            q_prev: vec![Vec6::zeros(); nn],
            v_half: vec![Vec6::zeros(); nn],
            v_new: vec![Vec6::zeros(); nn],
            f_int: vec![Vec6::zeros(); nn],
            f_int_prev: vec![Vec6::zeros(); nn],
            g_prev: vec![0.0; 6 * nn],
            g_cur: vec![0.0; 6 * nn],
            d_prev: vec![0.0; 6 * nn],
            d_cur: vec![0.0; 6 * nn],
            reactions: vec![0.0; nc],
            selective,
            ties,
            supports,
            energy: Energy::default(),
            step: 0,
            time: 0.0,
            started: false,
            guard_length,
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
        crate::error::check_len("set_initial: q0", q0.len(), nn)?;
        crate::error::check_len("set_initial: v0", v0.len(), nn)?;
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
        self.set_initial_ties()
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

    /// Reactions at the last step (N, N·mm): the constraints in order, then six per rigid tie,
    /// then one per normal support (see [`BoundaryConditions`]).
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

    /// Runs `n_steps` steps (or until the observer asks to stop), calling `on_start` (or
    /// `on_resume`) before them and `on_finish` after them. `on_finish` receives the context of
    /// the last step taken, the one its `on_step` received (so the run's final state is the
    /// consistent step `n = steps − 1`: `Q^n` with `F_int(Q^n)`, the reactions of step n and
    /// the states committed at `Q^n`), or the initial state when no step was ever taken; see
    /// [`StepContext`]. The solver itself has then moved on to `Q^{n+1}` ([`Explicit::q`]).
    pub fn run<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        n_steps: usize,
        observer: &mut O,
    ) -> Result<ExplicitSummary> {
        // A run continued from a checkpoint ([`resume_from`]) counts its steps from 0 as the
        // interrupted one did.
        let mut n_steps = n_steps;
        match RESUME.with(|r| r.borrow_mut().take()) {
            Some(json) if self.step == 0 => {
                let mut ck: ExplicitCheckpoint<L::State> = parse_checkpoint(&json)?;
                let saved = std::mem::take(&mut ck.observers);
                *self = Explicit::restore(model, ck)?;
                n_steps = n_steps.saturating_sub(self.step);
                observer.restore_state(&saved);
                self.notify(model, observer, |o, c| o.on_resume(c));
            }
            other => {
                RESUME.with(|r| *r.borrow_mut() = other);
                self.notify(model, observer, |o, c| o.on_start(c));
            }
        }
        for _ in 0..n_steps {
            let mut probe = StopProbe {
                inner: &mut *observer,
                stop: false,
                checkpoint: false,
            };
            self.step(model, &mut probe)?;
            let (stop, checkpoint) = (probe.stop, probe.checkpoint);
            if checkpoint {
                let mut ck = self.checkpoint(model)?;
                observer.save_state(&mut ck.observers);
                let json = serde_json::to_string(&ck)
                    .map_err(|e| Error::Invalid(format!("checkpoint: {e}")))?;
                observer.on_checkpoint(self.step, &json);
            }
            if stop {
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
            target_time_step: self.opts.target_time_step,
            added_mass: self.selective.added_mass,
            added_mass_fraction: self.added_mass_fraction(),
            scaled_nodes: self.selective.scaled_nodes,
            energy: self.energy,
        }
    }

    fn notify<L: FacetLaw, O: Observer<L>>(
        &self,
        model: &Model<L>,
        observer: &mut O,
        f: impl FnOnce(&mut O, &StepContext<'_, L>),
    ) {
        let ctx = match self.last_step_context(model) {
            Some(ctx) => ctx,
            None => StepContext {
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
            },
        };
        f(observer, &ctx);
    }

    /// The observer context of the last step taken, `n = steps − 1`, as its `on_step` saw it
    /// (`Q^n`, `V^{n+½}`, `F_int(Q^n)`, the reactions of step n, the states committed at `Q^n`,
    /// the energies up to step n); `None` before the first step. What `on_finish` (and the
    /// `on_start` of a run that continues, and `on_resume`) receive.
    pub(super) fn last_step_context<'a, L: FacetLaw>(
        &'a self,
        model: &'a Model<L>,
    ) -> Option<StepContext<'a, L>> {
        let n = self.step.checked_sub(1).filter(|_| self.started)?;
        Some(StepContext {
            step: n,
            time: n as f64 * self.dt,
            dt: self.dt,
            mass_scaling: self.opts.mass_scaling,
            model,
            q: &self.q_prev,
            v: &self.v_half,
            f_int: &self.f_int_prev,
            reactions: &self.reactions,
            energy: &self.energy,
        })
    }
}

/// Forwards `on_step` and records `should_stop`.
struct StopProbe<'o, O> {
    inner: &'o mut O,
    stop: bool,
    checkpoint: bool,
}

impl<L: FacetLaw, O: Observer<L>> Observer<L> for StopProbe<'_, O> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.inner.on_step(ctx);
        self.stop = self.inner.should_stop(ctx);
        self.checkpoint = self.inner.wants_checkpoint(ctx);
    }
}
