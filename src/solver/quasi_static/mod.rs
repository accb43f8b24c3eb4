//! Quasi-static incremental Newton solver (formulation §5.1 in static form, §7.2).
//!
//! The solver reads the same [`BoundaryConditions`] as the explicit one — prescribed DOFs,
//! loads, rigid ties and normal supports — and, like it, borrows the [`Model`] in every call
//! instead of owning it. The step parameter λ is the *pseudo-time* of the histories: a
//! prescribed velocity `v(t)` moves its DOF by `∫₀^λ v`, a displacement history `d(t)` to
//! `d(λ)`, a load to `F(λ)`, so one set of boundary conditions gives the explicit run at time
//! t and the static solution at λ = t. [`History::Linear`] is proportional loading (λ as a load
//! factor). Rigid ties and normal supports are built into the unknowns (master–slave
//! elimination, `Q = S z`, see `reduction.rs`): a tied node component follows its body
//! exactly, a supported node slides exactly tangentially.
//!
//! Equilibrium of every free coordinate, `Sᵀ F_int(Q) = Sᵀ F_ext(λ)`, is followed in load
//! steps of a control parameter: λ itself, or — indirect (arc-length type) control — a linear
//! combination of displacements `τ = c·Q` (a crack-mouth opening, a lateral expansion, a gauge
//! elongation) that is increased step by step while λ becomes an unknown, so that softening
//! and snap-back in λ can be followed.
//!
//! Each step runs Newton iterations on the law's *trial* states (`Model::internal_forces` updates
//! every facet from its committed history); the history is committed only when the step
//! converges, and a failed attempt is reverted, cut in half and retried (up to
//! [`QuasiStaticOptions::max_cuts`] times), so failed iterations never touch the history.
//!
//! Per iteration, with the tangent `K` (elastic, secant or the law's consistent tangent, §5.1
//! `K_f = ℓA* Bᵀ D B`, transformed to `Sᵀ K S`) restricted to the free coordinates `f`,
//! prescribed ones `p` and the rates `û = dQ_p/dλ`, `F̂ = dF_ext/dλ` of the histories at the
//! current λ:
//!
//! ```text
//!   r   = F_ext,f(λ) − F_int,f(Q)                residual of the free coordinates
//!   δa  = K_ff⁻¹ r,   δb = K_ff⁻¹ (F̂_f − K_fp û_p)
//!   δQ_f = δa + δλ δb,   Q_p = Q_p(λ + δλ)
//!   displacement control: δλ = Δλ in the predictor, 0 afterwards
//!   indirect control:     δλ = (τ_target − c·Q − c_f·δa) / (c_f·δb + c_p·û_p)
//! ```
//!
//! The first iteration of a step (the predictor) uses the tangent of the committed state. A
//! backtracking line search on `‖r‖` scales the later corrections. A step has converged when
//! `‖r‖ ≤ tol_r · F_ref` (F_ref the larger of `‖F_int‖`, `‖F_ext(λ)‖` and a fraction of the
//! largest such norm seen so far) *and* the work of the residual on the next correction is
//! small, `|δQ_f · r| ≤ tol_e · F_ref · ‖ΔQ‖` (ΔQ the displacement increment of the step).
//!
//! The solver reports through the same [`Observer`] trait as the explicit one
//! ([`QuasiStatic::run_observed`]; see [`StepContext`] for what a quasi-static context holds).

mod reduction;

use reduction::Reduction;

use super::linear::{BlockPattern, FactorKind, FactorMode, FreeSystem, LinearSolverKind};
use crate::error::{check_positive, Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat3, Vec3, Vec6};
use crate::mechanics::{BoundaryConditions, History, Model, Prescribed, RefMotion};
use crate::solver::{Energy, Observer, StepContext};
use std::time::Instant;

#[cfg(feature = "parallel")]
use rayon::prelude::*;

/// How the steps are controlled.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Control {
    /// The load factor λ is the step parameter (displacement control when the loading is
    /// prescribed displacements, load control with forces).
    #[default]
    LoadFactor,
    /// Indirect (arc-length type) control: the step parameter is `τ = Σ c_i Q[dof_i]` (mm or
    /// rad, weighted), and λ is solved for. The pairs are `(dof, c_i)`; a DOF may be free or
    /// prescribed. The combination must respond to λ (`c·∂Q/∂λ ≠ 0`).
    Indirect(Vec<(usize, f64)>),
}

/// The tangent matrix of the Newton iterations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum NewtonTangent {
    /// The initial elastic stiffness, factorised once for the whole analysis (modified Newton).
    Elastic,
    /// The secant stiffness `D = diag(σ_α/e_α)` of every facet (clamped to
    /// `[floor·E_α, E_max,α]`, elastic where `e_α = 0`), refactorised every iteration; always
    /// symmetric, positive definite once the model is constrained.
    Secant,
    /// The law's consistent tangent `∂σ/∂e` ([`FacetLaw::tangent`]) at the current trial states,
    /// refactorised every iteration (full Newton). Default.
    #[default]
    Consistent,
}

/// Options of the [`QuasiStatic`] solver; `Default` gives the documented values.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuasiStaticOptions {
    /// Tangent of the iterations (default [`NewtonTangent::Consistent`]).
    pub tangent: NewtonTangent,
    /// Tangents tried, in order, on the same increment when an attempt with `tangent` fails,
    /// before the increment is cut (default `[Secant]`).
    pub fallback: Vec<NewtonTangent>,
    /// Newton corrections per attempt, the predictor included (default 25).
    pub max_iterations: usize,
    /// Relative residual tolerance tol_r on the free DOFs (default 1e-6).
    pub residual_tolerance: f64,
    /// Energy-norm tolerance tol_e: the work `|δQ_f·r|` of the residual on the next correction
    /// must not exceed `tol_e · F_ref · ‖ΔQ‖` (‖ΔQ‖ the step's displacement increment; default
    /// 1e-9).
    pub energy_tolerance: f64,
    /// The force reference never falls below this fraction of the largest reference seen so
    /// far, so that far past the peak the tolerance stays meaningful (default 1e-2).
    pub reference_floor: f64,
    /// Backtracking steps of the line search on ‖r‖ (0 = full Newton steps; default 4).
    pub line_search: usize,
    /// Halvings of a failing increment before [`Error::NoConvergence`] (default 8).
    pub max_cuts: usize,
    /// Increment growth factor after an easy step (default 1.5).
    pub growth: f64,
    /// A step is easy when it converged in at most this many iterations without cuts (default 4).
    pub easy_iterations: usize,
    /// Increments of [`QuasiStatic::run_to`] never exceed this multiple of its initial increment
    /// (default 4).
    pub max_increment_factor: f64,
    /// Smallest diagonal entry of a secant or consistent facet tangent, as a fraction of the
    /// elastic modulus: a smaller |entry| (an open crack) is raised to it, so that a node whose
    /// facets are all open keeps a tiny stiffness (default 1e-6).
    pub tangent_floor: f64,
    /// Levenberg–Marquardt damping of the corrections (0 = off, the default): when the line
    /// search finds no decrease of ‖r‖, the correction is recomputed from the same iterate with
    /// `K + μ·diag|K|`, μ starting at this value and growing ×10 on every further failure (up to
    /// 100), shrinking ×10 after a successful correction (and dropped below it). It changes the
    /// path of the iterations only, not the converged solution; it helps where the consistent
    /// tangent is indefinite or wrong in the direction taken (softening facets that unload).
    pub damping: f64,
    /// Linear solver (default sparse direct).
    pub linear: LinearSolverKind,
    /// Parallel factorisations and solves (faer over the current rayon pool; default true).
    pub parallel_linear: bool,
}

impl Default for QuasiStaticOptions {
    fn default() -> Self {
        QuasiStaticOptions {
            tangent: NewtonTangent::Consistent,
            fallback: vec![NewtonTangent::Secant],
            max_iterations: 25,
            residual_tolerance: 1e-6,
            energy_tolerance: 1e-9,
            reference_floor: 1e-2,
            line_search: 4,
            max_cuts: 8,
            growth: 1.5,
            easy_iterations: 4,
            max_increment_factor: 4.0,
            tangent_floor: 1e-6,
            damping: 0.0,
            linear: LinearSolverKind::Direct,
            parallel_linear: true,
        }
    }
}

impl QuasiStaticOptions {
    /// Checks every option; the error names the option and its value.
    pub fn validate(&self) -> Result<()> {
        if self.max_iterations == 0 {
            return Err(Error::param("max_iterations", 0, "must be >= 1"));
        }
        check_positive("residual_tolerance", self.residual_tolerance)?;
        check_positive("energy_tolerance", self.energy_tolerance)?;
        if !(self.reference_floor.is_finite() && (0.0..=1.0).contains(&self.reference_floor)) {
            return Err(Error::param(
                "reference_floor",
                self.reference_floor,
                "must be in [0, 1]",
            ));
        }
        if !(self.growth.is_finite() && self.growth >= 1.0) {
            return Err(Error::param(
                "growth",
                self.growth,
                "must be finite and >= 1",
            ));
        }
        if !(self.max_increment_factor.is_finite() && self.max_increment_factor >= 1.0) {
            return Err(Error::param(
                "max_increment_factor",
                self.max_increment_factor,
                "must be finite and >= 1",
            ));
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(Error::param(
                "damping",
                self.damping,
                "must be finite and >= 0",
            ));
        }
        if !(self.tangent_floor.is_finite() && (0.0..1.0).contains(&self.tangent_floor)) {
            return Err(Error::param(
                "tangent_floor",
                self.tangent_floor,
                "must be in [0, 1)",
            ));
        }
        Ok(())
    }
}

/// The outcome of one converged step.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepResult {
    /// Step number (1-based, converged steps only).
    pub step: usize,
    /// Load factor (pseudo-time) λ at the end of the step.
    pub lambda: f64,
    /// Control value at the end of the step: λ for [`Control::LoadFactor`], `c·Q` for
    /// [`Control::Indirect`].
    pub control: f64,
    /// Increment of the control value taken by this step (after cuts).
    pub increment: f64,
    /// Newton corrections of the converged attempt, the predictor included (1 for a linear law).
    pub iterations: usize,
    /// Halvings of the increment before it converged.
    pub cuts: usize,
    /// Failed attempts in this step (cuts and tangent fallbacks).
    pub failed_attempts: usize,
    /// Tangent of the converged attempt.
    pub tangent: NewtonTangent,
    /// Relative residual norms `‖r‖/F_ref` of the converged attempt, one per evaluation at an
    /// accepted iterate.
    pub residuals: Vec<f64>,
    /// Per Newton iterate of the converged attempt: the number of facets whose normal strain
    /// e_N changed sign (tension ↔ compression branch) from the previous iterate (the first
    /// entry counts from the committed state). Facets that keep flipping in the later entries
    /// are the signature of a discontinuity of the law at e_N = 0.
    pub sign_changes: Vec<usize>,
    /// Final energy-norm ratio `|δQ_f·r| / (F_ref ‖ΔQ‖)`.
    pub energy_ratio: f64,
    /// Reactions of the converged state in the layout of
    /// [`BoundaryConditions::n_reactions`] (N or N·mm): one per constraint (`F_int − F_ext` at
    /// its DOF, the force the constraint exerts on the node), six `[F; M]` per rigid tie (what
    /// the ground applies to the body at its reference point: the reaction of its fixed and
    /// prescribed DOFs, the spring force on the others), one per normal support (N along its
    /// normal).
    pub reactions: Vec<f64>,
    /// Internal-force evaluations in the step (all attempts, line search included).
    pub evaluations: usize,
    /// Numeric factorisations in the step (all attempts).
    pub factorizations: usize,
    /// Wall time of assembly (material matrices + stiffness), s.
    pub assembly_time: f64,
    /// Wall time of factorisations and linear solves, s.
    pub linear_time: f64,
    /// Wall time of the whole step, s.
    pub wall_time: f64,
    /// Factorisation used in the last iteration.
    pub factor: Option<FactorKind>,
}

/// Version of the [`QuasiStaticCheckpoint`] layout this build writes and reads.
pub const QUASI_STATIC_CHECKPOINT_FORMAT: u32 = 2;

/// A restart point of a quasi-static analysis ([`QuasiStatic::checkpoint`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: serde::Serialize + serde::de::DeserializeOwned")]
pub struct QuasiStaticCheckpoint<S> {
    /// Layout version ([`QUASI_STATIC_CHECKPOINT_FORMAT`]).
    pub format: u32,
    /// DOFs of the model (6 per node).
    pub n_dofs: usize,
    /// Committed generalized coordinates (6 per node, then 6 per tie body; mm, rad).
    pub q: Vec<f64>,
    /// Committed load factor λ.
    pub lambda: f64,
    /// Free residual at the committed state (N, N·mm; generalized coordinates).
    pub r_committed: Vec<f64>,
    /// Internal forces at the committed state (flat; N, N·mm).
    pub fint_committed: Vec<f64>,
    /// Largest reference force norm seen (N).
    pub max_ref: f64,
    /// Converged steps.
    pub step: usize,
    /// Totals over the steps.
    pub stats: Statistics,
    /// Work of the converged node forces so far, N·mm.
    pub external_work: f64,
    /// Committed law state of every facet.
    pub states: Vec<S>,
    /// Committed strains of every facet.
    pub strains: Vec<[f64; 3]>,
    /// The model's accumulated facet internal work, N·mm.
    pub internal_work: f64,
}

/// Totals over all steps so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Statistics {
    /// Converged steps.
    pub steps: usize,
    /// Newton corrections of the converged attempts.
    pub iterations: usize,
    /// Increment halvings.
    pub cuts: usize,
    /// Failed attempts (cuts and tangent fallbacks).
    pub failed_attempts: usize,
    /// Internal-force evaluations.
    pub evaluations: usize,
    /// Numeric factorisations.
    pub factorizations: usize,
    /// Assembly wall time, s.
    pub assembly_time: f64,
    /// Factorisation and solve wall time, s.
    pub linear_time: f64,
}

/// Why an attempt failed (recorded in the error message).
enum Failure {
    Iterations,
    Diverged(String),
    Linear(String),
    Control(String),
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Iterations => write!(f, "iteration limit reached"),
            Failure::Diverged(m) => write!(f, "diverged: {m}"),
            Failure::Linear(m) => write!(f, "linear solve failed: {m}"),
            Failure::Control(m) => write!(f, "indirect control failed: {m}"),
        }
    }
}

/// Converged attempt data.
struct Converged {
    iterations: usize,
    residuals: Vec<f64>,
    sign_changes: Vec<usize>,
    energy_ratio: f64,
}

/// How a prescribed generalized coordinate moves with λ.
#[derive(Clone, Debug)]
enum Drive {
    /// A velocity or displacement history of λ.
    Motion(Prescribed),
    /// Held at zero (a fixed tie-body DOF).
    Zero,
}

impl Drive {
    fn value(&self, lambda: f64) -> f64 {
        match self {
            Drive::Motion(Prescribed::Velocity(h)) => h.integral(lambda),
            Drive::Motion(Prescribed::Displacement(h)) => h.value(lambda),
            Drive::Zero => 0.0,
        }
    }

    fn rate(&self, lambda: f64) -> f64 {
        match self {
            Drive::Motion(Prescribed::Velocity(h)) => h.value(lambda),
            Drive::Motion(Prescribed::Displacement(h)) => h.rate(lambda),
            Drive::Zero => 0.0,
        }
    }

    fn varies(&self) -> bool {
        match self {
            Drive::Motion(Prescribed::Velocity(h)) => h != &History::Constant(0.0),
            Drive::Motion(Prescribed::Displacement(h)) => !matches!(h, History::Constant(_)),
            Drive::Zero => false,
        }
    }
}

/// The quasi-static solver: boundary conditions, control and options, and the converged state
/// of the model it is driven with (the model itself is borrowed by every call, as by
/// [`crate::solver::Explicit`]).
///
/// ```no_run
/// # use ldpm::solver::quasi_static::*;
/// # use ldpm::mechanics::{BoundaryConditions, Dof, History};
/// # fn f<L: ldpm::law::FacetLaw>(model: &mut ldpm::mechanics::Model<L>) -> ldpm::Result<()> {
/// let mut bcs = BoundaryConditions::new();
/// bcs.fix(0, Dof::Ux);
/// // Node 7 moves 0.01 mm along z per unit of λ.
/// let push = bcs.displacement(7, Dof::Uz, History::Linear { rate: 0.01 });
/// let mut qs = QuasiStatic::new(model, bcs, Control::LoadFactor, QuasiStaticOptions::default())?;
/// for s in qs.run_to(model, 1.0, 0.05)? {
///     println!("λ = {} reaction = {} ({} iterations)", s.lambda, s.reactions[push], s.iterations);
/// }
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct QuasiStatic {
    bcs: BoundaryConditions,
    control: Control,
    /// The indirect control's combination on the generalized coordinates.
    control_z: Vec<(usize, f64)>,
    opts: QuasiStaticOptions,
    n_nodes: usize,
    n_facets: usize,
    n_dofs: usize,
    red: Reduction,
    /// Prescribed generalized coordinates and their motion.
    presc: Vec<(usize, Drive)>,
    /// Generalized coordinates that are not unknowns (held by the map or prescribed).
    fixed: Vec<bool>,
    /// Rates `dQ_p/dλ` and `dF_ext/dλ` on the generalized coordinates at `rates_at`.
    uhat: Vec<f64>,
    fhat: Vec<f64>,
    rates_at: Option<f64>,
    pattern: BlockPattern,
    /// Pattern of `Sᵀ K S` (`None` when `S = I`).
    zpattern: Option<BlockPattern>,
    system: FreeSystem,
    kvals: Vec<f64>,
    zvals: Vec<f64>,
    dmat: Vec<Mat3>,
    /// Whether the current factorisation is of the elastic tangent (reusable).
    elastic_factored: bool,
    /// Position of every diagonal entry in the CSR values of the generalized system.
    diag_pos: Vec<usize>,
    /// Current Levenberg–Marquardt damping μ of the factorisation (0 = none).
    mu: f64,
    /// δb = K_ff⁻¹(F̂_f − K_fp û_p) of the current factorisation and rates.
    db: Option<Vec<f64>>,
    /// Committed generalized coordinates.
    q: Vec<f64>,
    lambda: f64,
    /// Free residual at the committed state.
    r_committed: Vec<f64>,
    /// Internal forces of the committed state (flat, node DOFs).
    fint_committed: Vec<f64>,
    // Work arrays of the current iterate.
    qt: Vec<f64>,
    fint: Vec<f64>,
    fz: Vec<f64>,
    fext_q: Vec<f64>,
    fext_z: Vec<f64>,
    r: Vec<f64>,
    q6: Vec<Vec6>,
    f6: Vec<Vec6>,
    max_ref: f64,
    step: usize,
    stats: Statistics,
    /// Trapezoidal work of the converged node forces, N·mm.
    external_work: f64,
    // Per-step counters.
    evals: usize,
    assembly_time: f64,
}

impl QuasiStatic {
    /// A solver for `model` (whose committed state must be the undeformed one, Q = 0) under
    /// `bcs` (histories of the pseudo-time λ) with `control`.
    ///
    /// Errors: invalid boundary conditions ([`BoundaryConditions::validate`]); what the
    /// quasi-static elimination does not support (a node in two ties, a node both tied and
    /// supported, a prescribed translation on a supported node, dependent support normals); an
    /// indirect control with an out-of-range DOF, non-finite or all-zero coefficients, or
    /// without any history that varies with λ; invalid options.
    pub fn new<L: FacetLaw>(
        model: &mut Model<L>,
        bcs: BoundaryConditions,
        control: Control,
        options: QuasiStaticOptions,
    ) -> Result<Self> {
        options.validate()?;
        let nn = model.n_nodes();
        let nd = 6 * nn;
        bcs.validate(nn)?;
        let red = Reduction::new(&bcs, model.positions())?;
        let nz = red.n_z();
        let mut fixed = red.held.clone();
        let mut presc: Vec<(usize, Drive)> = Vec::new();
        for c in &bcs.constraints {
            let z = red.own_coordinate(c.node as usize, c.dof);
            fixed[z] = true;
            presc.push((z, Drive::Motion(c.motion.clone())));
        }
        for (b, tie) in bcs.ties.iter().enumerate() {
            for (d, m) in tie.motion.iter().enumerate() {
                let z = red.body_offset(b) + d;
                match m {
                    RefMotion::Fixed => {
                        fixed[z] = true;
                        presc.push((z, Drive::Zero));
                    }
                    RefMotion::Prescribed(p) => {
                        fixed[z] = true;
                        presc.push((z, Drive::Motion(p.clone())));
                    }
                    RefMotion::Free | RefMotion::Force(_) => {}
                }
            }
        }
        let mut control_z = Vec::new();
        if let Control::Indirect(c) = &control {
            if c.is_empty() || c.iter().all(|&(_, w)| w == 0.0) {
                return Err(Error::Invalid(
                    "indirect control: the combination has no non-zero coefficient".into(),
                ));
            }
            for (i, &(dof, w)) in c.iter().enumerate() {
                if dof >= nd {
                    return Err(Error::param(
                        &format!("control[{i}].dof"),
                        dof,
                        &format!("must be < 6·n_nodes = {nd}"),
                    ));
                }
                if !w.is_finite() {
                    return Err(Error::param(
                        &format!("control[{i}].coefficient"),
                        w,
                        "must be finite",
                    ));
                }
            }
            let loads_vary = bcs
                .loads
                .iter()
                .any(|l| !matches!(l.force, History::Constant(_)))
                || bcs.ties.iter().any(|t| {
                    t.motion.iter().any(
                        |m| matches!(m, RefMotion::Force(h) if !matches!(h, History::Constant(_))),
                    )
                });
            if !loads_vary && !presc.iter().any(|(_, d)| d.varies()) {
                return Err(Error::Invalid(
                    "indirect control needs a load pattern: a prescribed motion or a load that \
                     varies with λ"
                        .into(),
                ));
            }
            control_z = red.combination(c);
        }
        let pattern = BlockPattern::new(model);
        let zpattern = red.pattern(&pattern);
        let zp = zpattern.as_ref().unwrap_or(&pattern);
        let system = FreeSystem::new(zp, &fixed, options.linear, options.parallel_linear)?;
        let nfree = system.n_free();
        let nf = model.n_facets();
        let diag_pos: Vec<usize> = (0..nz)
            .map(|i| {
                let (a, b) = (zp.row_ptr()[i], zp.row_ptr()[i + 1]);
                a + zp.col_idx()[a..b].iter().position(|&c| c == i).unwrap_or(0)
            })
            .collect();
        let mut s = QuasiStatic {
            bcs,
            control,
            control_z,
            opts: options,
            n_nodes: nn,
            n_facets: nf,
            n_dofs: nd,
            red,
            presc,
            fixed,
            uhat: vec![0.0; nz],
            fhat: vec![0.0; nz],
            rates_at: None,
            pattern,
            zpattern,
            system,
            kvals: Vec::new(),
            zvals: Vec::new(),
            dmat: vec![Mat3::zeros(); nf],
            elastic_factored: false,
            diag_pos,
            mu: 0.0,
            db: None,
            q: vec![0.0; nz],
            lambda: 0.0,
            r_committed: vec![0.0; nfree],
            fint_committed: vec![0.0; nd],
            qt: vec![0.0; nz],
            fint: vec![0.0; nd],
            fz: vec![0.0; nz],
            fext_q: vec![0.0; nd],
            fext_z: vec![0.0; nz],
            r: vec![0.0; nfree],
            q6: vec![Vec6::zeros(); nn],
            f6: vec![Vec6::zeros(); nn],
            max_ref: 0.0,
            step: 0,
            stats: Statistics::default(),
            external_work: 0.0,
            evals: 0,
            assembly_time: 0.0,
        };
        // Residual of the initial state (zero for a virgin model).
        s.qt.copy_from_slice(&s.q);
        s.evaluate(model, 0.0)
            .map_err(|f| Error::Invalid(f.to_string()))?;
        model.revert();
        s.r_committed.copy_from_slice(&s.r);
        s.fint_committed.copy_from_slice(&s.fint);
        s.evals = 0;
        Ok(s)
    }

    /// Errors unless `model` has the node and facet counts of the one this solver was built
    /// for.
    fn check_model<L: FacetLaw>(&self, model: &Model<L>) -> Result<()> {
        crate::error::check_len("quasi-static model nodes", model.n_nodes(), self.n_nodes)?;
        crate::error::check_len("quasi-static model facets", model.n_facets(), self.n_facets)
    }

    /// The boundary conditions.
    pub fn boundary_conditions(&self) -> &BoundaryConditions {
        &self.bcs
    }

    /// The control.
    pub fn control(&self) -> &Control {
        &self.control
    }

    /// The options.
    pub fn options(&self) -> &QuasiStaticOptions {
        &self.opts
    }

    /// Replaces the options for the following steps (validated; a change of the linear solver
    /// rebuilds the free-coordinate system).
    pub fn set_options(&mut self, options: QuasiStaticOptions) -> Result<()> {
        options.validate()?;
        if options.linear != self.opts.linear
            || options.parallel_linear != self.opts.parallel_linear
        {
            let zp = self.zpattern.as_ref().unwrap_or(&self.pattern);
            self.system =
                FreeSystem::new(zp, &self.fixed, options.linear, options.parallel_linear)?;
            self.elastic_factored = false;
            self.db = None;
        }
        self.opts = options;
        Ok(())
    }

    /// Committed load factor (pseudo-time) λ.
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Committed DOFs, flat (`6·node + c`; mm and rad).
    pub fn dofs(&self) -> Vec<f64> {
        let mut q6 = vec![Vec6::zeros(); self.n_nodes];
        self.red.expand(&self.q, &mut q6);
        q6.iter().flat_map(|v| v.iter().copied()).collect()
    }

    /// Committed DOFs per node `[u; θ]` (mm, rad).
    pub fn displacements(&self) -> Vec<Vec6> {
        let mut q6 = vec![Vec6::zeros(); self.n_nodes];
        self.red.expand(&self.q, &mut q6);
        q6
    }

    /// Committed displacements `[U; Θ]` of the body of rigid tie `b` (mm, rad) at its reference
    /// point.
    pub fn tie_displacement(&self, b: usize) -> Option<Vec6> {
        (b < self.bcs.ties.len()).then(|| {
            let o = self.red.body_offset(b);
            Vec6::from_column_slice(&self.q[o..o + 6])
        })
    }

    /// Committed internal forces, flat (N, N·mm).
    pub fn internal_forces(&self) -> &[f64] {
        &self.fint_committed
    }

    /// External forces of the histories at λ on the node DOFs (`fq`, flat) and on the
    /// generalized coordinates (`fz`): the values, or with `rate` their λ-rates.
    fn external(&self, lambda: f64, rate: bool, fq: &mut [f64], fz: &mut [f64]) {
        fq.iter_mut().for_each(|v| *v = 0.0);
        let at = |h: &History| {
            if rate {
                h.rate(lambda)
            } else {
                h.value(lambda)
            }
        };
        for l in &self.bcs.loads {
            fq[6 * l.node as usize + l.dof.index()] += at(&l.force);
        }
        self.red.contract(fq, fz);
        for (b, tie) in self.bcs.ties.iter().enumerate() {
            for (d, m) in tie.motion.iter().enumerate() {
                if let RefMotion::Force(h) = m {
                    fz[self.red.body_offset(b) + d] += at(h);
                }
            }
        }
    }

    /// Reactions of the committed state in the layout of [`BoundaryConditions::n_reactions`]
    /// (see [`StepResult::reactions`]; N, N·mm).
    pub fn reactions(&self) -> Vec<f64> {
        let nd = self.n_dofs;
        let mut fq = vec![0.0; nd];
        let mut fz = vec![0.0; self.red.n_z()];
        self.external(self.lambda, false, &mut fq, &mut fz);
        // Node forces the supports must balance: F_int − F_ext.
        let net: Vec<f64> = self
            .fint_committed
            .iter()
            .zip(&fq)
            .map(|(a, b)| a - b)
            .collect();
        let mut out = Vec::with_capacity(self.bcs.n_reactions());
        for c in &self.bcs.constraints {
            out.push(net[6 * c.node as usize + c.dof.index()]);
        }
        for (b, tie) in self.bcs.ties.iter().enumerate() {
            let mut s = Vec6::zeros();
            for &i in &self.red.tie_nodes[b] {
                if let Some((tied, t)) = self.red.tie_of(i) {
                    for c in (0..6).filter(|&c| tied[c]) {
                        for k in 0..6 {
                            s[k] += t[(c, k)] * net[6 * i + c];
                        }
                    }
                }
            }
            let zb = self.tie_displacement(b).unwrap_or_else(Vec6::zeros);
            let spring = tie
                .stiffness
                .as_ref()
                .map_or_else(Vec6::zeros, |k| -(k * zb));
            for d in 0..6 {
                out.push(if tie.motion[d].is_prescribed() {
                    s[d]
                } else {
                    spring[d]
                });
            }
        }
        let mut sup = vec![0.0; self.bcs.supports.len()];
        for g in &self.red.supports {
            let f = Vec3::new(net[6 * g.node], net[6 * g.node + 1], net[6 * g.node + 2]);
            let mut rhs = Vec3::zeros();
            for (j, (_, n)) in g.items.iter().enumerate() {
                rhs[j] = n.dot(&f);
            }
            let lam = g.gram_inv * rhs;
            for (j, (k, _)) in g.items.iter().enumerate() {
                sup[*k] = lam[j];
            }
        }
        out.extend(sup);
        out
    }

    /// The control value of the committed state: λ, or `c·Q` for the indirect control.
    pub fn control_value(&self) -> f64 {
        self.control_of(&self.q, self.lambda)
    }

    /// Totals over all steps.
    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    /// Converged steps so far.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// The energies of the committed state: the internal work of the facets, the external work
    /// (trapezoidal rule on the converged node forces, which equal the loads plus the reactions
    /// at equilibrium), the facets' elastic and dissipated energies; no kinetic energy.
    pub fn energy<L: FacetLaw>(&self, model: &Model<L>) -> Energy {
        Energy {
            external_work: self.external_work,
            internal_work: model.internal_work(),
            elastic: model.elastic_energy(),
            dissipated: model.dissipated_energy(),
            ..Energy::default()
        }
    }

    /// Captures a restart point between steps: the committed coordinates, load factor,
    /// residual and forces, the step count and totals, and the model's committed history. A
    /// solver built like this one (same model, boundary conditions, control and options) and
    /// [`Self::restore`]d from it continues bit for bit like the uninterrupted one (the
    /// factorisations are recomputed: the predictor of every step factorises the committed
    /// state's tangent anyway).
    pub fn checkpoint<L: FacetLaw>(
        &self,
        model: &Model<L>,
    ) -> Result<QuasiStaticCheckpoint<L::State>> {
        self.check_model(model)?;
        if model.has_trial() {
            return Err(Error::Invalid(
                "checkpoint: the model has an uncommitted trial state".into(),
            ));
        }
        Ok(QuasiStaticCheckpoint {
            format: QUASI_STATIC_CHECKPOINT_FORMAT,
            n_dofs: self.n_dofs,
            q: self.q.clone(),
            lambda: self.lambda,
            r_committed: self.r_committed.clone(),
            fint_committed: self.fint_committed.clone(),
            max_ref: self.max_ref,
            step: self.step,
            stats: self.stats,
            external_work: self.external_work,
            states: model.committed_states().to_vec(),
            strains: model.committed_strains().into_owned(),
            internal_work: model.internal_work(),
        })
    }

    /// Restores a [`Self::checkpoint`] into a solver built like the one that took it, and its
    /// history into `model`. Errors on another format or when the sizes do not match.
    pub fn restore<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        ck: QuasiStaticCheckpoint<L::State>,
    ) -> Result<()> {
        self.check_model(model)?;
        if ck.format != QUASI_STATIC_CHECKPOINT_FORMAT {
            return Err(Error::Invalid(format!(
                "resume: the quasi-static checkpoint has format {}, this ldpm reads format \
                 {QUASI_STATIC_CHECKPOINT_FORMAT}; start the run again",
                ck.format
            )));
        }
        let nf = self.r_committed.len();
        let nz = self.q.len();
        if ck.n_dofs != self.n_dofs
            || ck.q.len() != nz
            || ck.fint_committed.len() != self.n_dofs
            || ck.r_committed.len() != nf
        {
            return Err(Error::Invalid(format!(
                "restore: the checkpoint has {} DOFs ({} coordinates, {} free), the solver {} \
                 ({nz} coordinates, {nf} free)",
                ck.n_dofs,
                ck.q.len(),
                ck.r_committed.len(),
                self.n_dofs
            )));
        }
        model.restore_history(ck.states, ck.strains, ck.internal_work)?;
        self.q = ck.q;
        self.qt.copy_from_slice(&self.q);
        self.lambda = ck.lambda;
        self.r_committed = ck.r_committed;
        self.r.copy_from_slice(&self.r_committed);
        self.fint_committed = ck.fint_committed;
        self.fint.copy_from_slice(&self.fint_committed);
        self.max_ref = ck.max_ref;
        self.step = ck.step;
        self.stats = ck.stats;
        self.external_work = ck.external_work;
        self.elastic_factored = false;
        self.db = None;
        self.rates_at = None;
        self.mu = 0.0;
        Ok(())
    }

    fn control_of(&self, q: &[f64], lambda: f64) -> f64 {
        match &self.control {
            Control::LoadFactor => lambda,
            Control::Indirect(_) => self.control_z.iter().map(|&(d, w)| w * q[d]).sum(),
        }
    }

    /// Internal forces at `self.qt`, residual of the free coordinates at load factor `lambda`
    /// into `self.r`; returns `(‖r‖, F_ref)`.
    fn evaluate<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        lambda: f64,
    ) -> std::result::Result<(f64, f64), Failure> {
        self.red.expand(&self.qt, &mut self.q6);
        self.evals += 1;
        model.set_clock(self.step + 1, lambda);
        model
            .internal_forces(&self.q6, &mut self.f6)
            .map_err(|e| Failure::Diverged(e.to_string()))?;
        for (n, f) in self.f6.iter().enumerate() {
            self.fint[6 * n..6 * n + 6].copy_from_slice(f.as_slice());
        }
        self.red.contract(&self.fint, &mut self.fz);
        for (b, tie) in self.bcs.ties.iter().enumerate() {
            if let Some(k) = &tie.stiffness {
                let o = self.red.body_offset(b);
                let f = k * Vec6::from_column_slice(&self.qt[o..o + 6]);
                for d in 0..6 {
                    self.fz[o + d] += f[d];
                }
            }
        }
        let (mut fq, mut fzx) = (
            std::mem::take(&mut self.fext_q),
            std::mem::take(&mut self.fext_z),
        );
        self.external(lambda, false, &mut fq, &mut fzx);
        self.fext_q = fq;
        self.fext_z = fzx;
        let free = self.system.free_dofs();
        let mut rr = 0.0;
        for (i, &g) in free.iter().enumerate() {
            let v = self.fext_z[g] - self.fz[g];
            self.r[i] = v;
            rr += v * v;
        }
        let fi: f64 = self.fint.iter().map(|v| v * v).sum::<f64>().sqrt();
        let fe: f64 = self.fext_z.iter().map(|v| v * v).sum::<f64>().sqrt();
        let reference = fi.max(fe);
        let norm = rr.sqrt();
        if !norm.is_finite() {
            return Err(Failure::Diverged("non-finite residual".into()));
        }
        Ok((norm, reference))
    }

    /// Material matrices of every facet for `tangent` at the model's current states into
    /// `self.dmat`; returns whether all are symmetric.
    fn material_matrices<L: FacetLaw>(&mut self, model: &Model<L>, tangent: NewtonTangent) -> bool {
        let law = model.law();
        let (en, et) = law.elastic_moduli();
        let emax = law.max_normal_modulus().max(en);
        let floor = self.opts.tangent_floor;
        let elastic = Mat3::from_diagonal(&Vec3::new(en, et, et));
        let states = model.states();
        let strains = model.strains();
        let f = |k: usize| -> Mat3 {
            match tangent {
                NewtonTangent::Elastic => elastic,
                NewtonTangent::Secant => {
                    let s = L::traction(&states[k]);
                    let e = strains[k];
                    let lim = [(en, emax), (et, et), (et, et)];
                    let mut d = Vec3::zeros();
                    for a in 0..3 {
                        let (e0, hi) = lim[a];
                        d[a] = if e[a] != 0.0 {
                            (s[a] / e[a]).clamp(floor * e0, hi)
                        } else {
                            e0
                        };
                    }
                    Mat3::from_diagonal(&d)
                }
                NewtonTangent::Consistent => {
                    let mut d = law.tangent(model.facet_info(k), &states[k]);
                    for a in 0..3 {
                        let lo = floor * elastic[(a, a)];
                        if d[(a, a)].abs() < lo {
                            d[(a, a)] = lo;
                        }
                    }
                    d
                }
            }
        };
        #[cfg(feature = "parallel")]
        self.dmat
            .par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(k, d)| *d = f(k));
        #[cfg(not(feature = "parallel"))]
        self.dmat
            .iter_mut()
            .enumerate()
            .for_each(|(k, d)| *d = f(k));
        self.dmat.iter().all(|d| {
            let scale = d.abs().max();
            let asym = (d - d.transpose()).abs().max();
            asym <= 1e-12 * scale
        })
    }

    /// Assembles and factorises the tangent at the model's current states.
    fn factor<L: FacetLaw>(
        &mut self,
        model: &Model<L>,
        tangent: NewtonTangent,
    ) -> std::result::Result<(), Failure> {
        if tangent == NewtonTangent::Elastic && self.elastic_factored {
            return Ok(());
        }
        let t0 = Instant::now();
        let symmetric = self.material_matrices(model, tangent);
        let dmat = &self.dmat;
        self.pattern.assemble(model, &|k| dmat[k], &mut self.kvals);
        if let Some(zp) = &self.zpattern {
            self.red
                .transform(&self.pattern, &self.kvals, zp, &mut self.zvals);
            for (b, tie) in self.bcs.ties.iter().enumerate() {
                if let Some(k) = &tie.stiffness {
                    self.red.add_body_block(zp, &mut self.zvals, b, k);
                }
            }
        }
        let vals = if self.zpattern.is_some() {
            &mut self.zvals
        } else {
            &mut self.kvals
        };
        if self.mu > 0.0 && tangent != NewtonTangent::Elastic {
            for &p in &self.diag_pos {
                vals[p] += self.mu * vals[p].abs();
            }
        }
        self.assembly_time += t0.elapsed().as_secs_f64();
        self.elastic_factored = false;
        self.db = None;
        let mode = match (tangent, symmetric) {
            (NewtonTangent::Consistent, true) => FactorMode::Symmetric,
            (NewtonTangent::Consistent, false) => FactorMode::General,
            _ => FactorMode::Spd,
        };
        let vals = if self.zpattern.is_some() {
            &self.zvals
        } else {
            &self.kvals
        };
        self.system
            .factor(vals, mode)
            .map_err(|e| Failure::Linear(e.to_string()))?;
        self.elastic_factored = tangent == NewtonTangent::Elastic;
        Ok(())
    }

    /// The rates `û = dQ_p/dλ`, `F̂ = dF_ext/dλ` of the histories at `lambda` into
    /// `self.uhat`, `self.fhat`; a change drops the cached load direction.
    fn update_rates(&mut self, lambda: f64) {
        if self.rates_at == Some(lambda) {
            return;
        }
        let nz = self.q.len();
        let mut u = vec![0.0; nz];
        for (z, d) in &self.presc {
            u[*z] = d.rate(lambda);
        }
        let mut fq = vec![0.0; self.n_dofs];
        let mut fz = vec![0.0; nz];
        self.external(lambda, true, &mut fq, &mut fz);
        if u != self.uhat || fz != self.fhat {
            self.uhat = u;
            self.fhat = fz;
            self.db = None;
        }
        self.rates_at = Some(lambda);
    }

    /// `δb = K_ff⁻¹ (F̂_f − K_fp û_p)` for the current factorisation and rates (cached).
    fn load_direction(&mut self) -> std::result::Result<Vec<f64>, Failure> {
        if let Some(db) = &self.db {
            return Ok(db.clone());
        }
        let mut ku = vec![0.0; self.q.len()];
        if self.uhat.iter().any(|&v| v != 0.0) {
            let (zp, vals) = match &self.zpattern {
                Some(zp) => (zp, &self.zvals),
                None => (&self.pattern, &self.kvals),
            };
            zp.mul_vec(vals, &self.uhat, &mut ku);
        }
        let mut b: Vec<f64> = self
            .system
            .free_dofs()
            .iter()
            .map(|&g| self.fhat[g] - ku[g])
            .collect();
        self.system
            .solve(&mut b)
            .map_err(|e| Failure::Linear(e.to_string()))?;
        self.db = Some(b.clone());
        Ok(b)
    }

    /// The correction `(δQ_f, δλ)` from the residual `self.r` with the current factorisation.
    /// `predictor_dl` is the load-factor increment of a displacement-controlled predictor;
    /// `target` the control target of an indirect step.
    fn correction(
        &mut self,
        lambda: f64,
        predictor_dl: Option<f64>,
        target: f64,
    ) -> std::result::Result<(Vec<f64>, f64), Failure> {
        self.update_rates(lambda);
        let mut da = self.r.clone();
        if da.iter().any(|&v| v != 0.0) {
            self.system
                .solve(&mut da)
                .map_err(|e| Failure::Linear(e.to_string()))?;
        }
        match &self.control {
            Control::LoadFactor => match predictor_dl {
                None => Ok((da, 0.0)),
                Some(dl) => {
                    let db = self.load_direction()?;
                    for (a, b) in da.iter_mut().zip(&db) {
                        *a += dl * b;
                    }
                    Ok((da, dl))
                }
            },
            Control::Indirect(_) => {
                let c = self.control_z.clone();
                let db = self.load_direction()?;
                let mut num = target - self.control_of(&self.qt, 0.0);
                let mut den = 0.0;
                for &(d, w) in &c {
                    match self.system.free_index(d) {
                        Some(i) => {
                            num -= w * da[i];
                            den += w * db[i];
                        }
                        None => den += w * self.uhat[d],
                    }
                }
                let scale: f64 = c.iter().map(|&(_, w)| w.abs()).sum();
                if !(den.is_finite() && den.abs() > 1e-300 && den.abs() > 1e-14 * scale) {
                    return Err(Failure::Control(format!(
                        "the controlled combination does not respond to the load factor \
                         (c·∂Q/∂λ = {den:e})"
                    )));
                }
                let dl = num / den;
                for (a, b) in da.iter_mut().zip(&db) {
                    *a += dl * b;
                }
                Ok((da, dl))
            }
        }
    }

    /// `qt = base + s·δ` on the free coordinates and the prescribed ones at `λ` (the held
    /// ones stay zero).
    fn set_iterate(&mut self, base: &[f64], delta: &[f64], s: f64, lambda: f64) {
        for (i, &g) in self.system.free_dofs().iter().enumerate() {
            self.qt[g] = base[g] + s * delta[i];
        }
        for (z, d) in &self.presc {
            self.qt[*z] = d.value(lambda);
        }
    }

    /// Number of facets whose trial e_N sign differs from `signs` (updated).
    fn sign_flips<L: FacetLaw>(model: &Model<L>, signs: &mut [bool]) -> usize {
        let mut n = 0;
        for (s, e) in signs.iter_mut().zip(model.strains().iter()) {
            let t = e[0] > 0.0;
            if t != *s {
                n += 1;
                *s = t;
            }
        }
        n
    }

    /// One Newton attempt of `increment` with `tangent`.
    fn attempt<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        increment: f64,
        tangent: NewtonTangent,
    ) -> std::result::Result<Converged, (Failure, Vec<f64>)> {
        let mut hist = Vec::new();
        let fail = |f: Failure, h: &Vec<f64>| Err((f, h.clone()));
        let target = self.control_value() + increment;
        self.mu = 0.0;
        // Predictor: tangent of the committed state.
        model.revert();
        if let Err(f) = self.factor(model, tangent) {
            return fail(f, &hist);
        }
        self.r.copy_from_slice(&self.r_committed);
        self.qt.copy_from_slice(&self.q);
        let pred = match self.control {
            Control::LoadFactor => Some(increment),
            Control::Indirect(_) => None,
        };
        let lam0 = self.lambda;
        let (delta, dl) = match self.correction(lam0, pred, target) {
            Ok(x) => x,
            Err(f) => return fail(f, &hist),
        };
        let mut lambda = self.lambda + dl;
        let base = self.q.clone();
        self.set_iterate(&base, &delta, 1.0, lambda);
        let mut iterations = 1;
        let (mut norm, mut reference) = match self.evaluate(model, lambda) {
            Ok(x) => x,
            Err(f) => return fail(f, &hist),
        };
        let mut signs: Vec<bool> = model
            .committed_strains()
            .iter()
            .map(|e| e[0] > 0.0)
            .collect();
        let mut flips = vec![Self::sign_flips(model, &mut signs)];
        let mut stalls = 0;
        loop {
            let fref = reference
                .max(self.opts.reference_floor * self.max_ref)
                .max(f64::MIN_POSITIVE);
            hist.push(norm / fref);
            let control_ok = match self.control {
                Control::LoadFactor => true,
                Control::Indirect(_) => {
                    let c = self.control_of(&self.qt, lambda);
                    (c - target).abs() <= 1e-9 * increment.abs().max(target.abs() * 1e-6)
                }
            };
            if norm <= self.opts.residual_tolerance * fref && control_ok {
                // Energy norm of the next correction, with the current factorisation.
                let (d, dlc) = match self.correction(lambda, None, target) {
                    Ok(x) => x,
                    Err(f) => return fail(f, &hist),
                };
                let e: f64 = d.iter().zip(&self.r).map(|(a, b)| a * b).sum::<f64>().abs();
                let dq: f64 = self
                    .qt
                    .iter()
                    .zip(&self.q)
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
                    .sqrt();
                let ratio = e / (fref * dq).max(f64::MIN_POSITIVE);
                if ratio <= self.opts.energy_tolerance || norm == 0.0 {
                    self.lambda = lambda;
                    self.max_ref = self.max_ref.max(reference);
                    return Ok(Converged {
                        iterations,
                        residuals: hist,
                        sign_changes: flips,
                        energy_ratio: ratio,
                    });
                }
                if iterations >= self.opts.max_iterations {
                    return fail(Failure::Iterations, &hist);
                }
                let cur = self.qt.clone();
                lambda += dlc;
                self.set_iterate(&cur, &d, 1.0, lambda);
                iterations += 1;
                match self.evaluate(model, lambda) {
                    Ok((n, r)) => {
                        norm = n;
                        reference = r;
                    }
                    Err(f) => return fail(f, &hist),
                }
                flips.push(Self::sign_flips(model, &mut signs));
                continue;
            }
            if iterations >= self.opts.max_iterations {
                return fail(Failure::Iterations, &hist);
            }
            if tangent != NewtonTangent::Elastic {
                if let Err(f) = self.factor(model, tangent) {
                    return fail(f, &hist);
                }
            }
            let (d, dlc) = match self.correction(lambda, None, target) {
                Ok(x) => x,
                Err(f) => return fail(f, &hist),
            };
            // Backtracking line search on ‖r‖ along (δQ, δλ).
            let cur = self.qt.clone();
            let lam_cur = lambda;
            let m0 = 0.5 * norm * norm;
            let mut s = 1.0;
            let mut best = (f64::INFINITY, 1.0, 0.0);
            let mut accepted = None;
            for ls in 0..=self.opts.line_search {
                self.set_iterate(&cur, &d, s, lam_cur + s * dlc);
                match self.evaluate(model, lam_cur + s * dlc) {
                    Ok((n, r)) => {
                        if n <= (1.0 - 1e-4 * s) * norm {
                            accepted = Some((n, r, s));
                            break;
                        }
                        if n < best.0 {
                            best = (n, s, r);
                        }
                        if ls < self.opts.line_search {
                            // Quadratic model of ½‖r(s)‖² with slope −‖r‖² at s = 0.
                            let ms = 0.5 * n * n;
                            let a = (ms - m0 + 2.0 * m0 * s) / (s * s);
                            let snew = if a > 0.0 { m0 / a } else { 0.5 * s };
                            s = snew.clamp(0.1 * s, 0.5 * s);
                        }
                    }
                    Err(_) if ls < self.opts.line_search => {
                        s *= 0.25;
                    }
                    Err(f) => return fail(f, &hist),
                }
            }
            let (n_new, r_new, s_acc) = match accepted {
                Some(a) => {
                    if self.mu > 0.0 {
                        self.mu *= 0.1;
                        if self.mu < self.opts.damping {
                            self.mu = 0.0;
                        }
                    }
                    a
                }
                None if self.opts.damping > 0.0
                    && tangent != NewtonTangent::Elastic
                    && self.mu < 100.0 =>
                {
                    // Damped correction from the same iterate: restore its trial states.
                    self.mu = if self.mu == 0.0 {
                        self.opts.damping
                    } else {
                        10.0 * self.mu
                    };
                    self.set_iterate(&cur, &d, 0.0, lam_cur);
                    match self.evaluate(model, lam_cur) {
                        Ok((n, r)) => {
                            norm = n;
                            reference = r;
                        }
                        Err(f) => return fail(f, &hist),
                    }
                    lambda = lam_cur;
                    iterations += 1;
                    continue;
                }
                None => {
                    stalls += 1;
                    if stalls > 3 {
                        return fail(Failure::Iterations, &hist);
                    }
                    // No sufficient decrease: take the best trial if it reduced ‖r‖, else the
                    // full step (non-monotone), and re-evaluate there.
                    let s_take = if best.0 < norm { best.1 } else { 1.0 };
                    self.set_iterate(&cur, &d, s_take, lam_cur + s_take * dlc);
                    match self.evaluate(model, lam_cur + s_take * dlc) {
                        Ok((n, r)) => (n, r, s_take),
                        Err(f) => return fail(f, &hist),
                    }
                }
            };
            lambda = lam_cur + s_acc * dlc;
            flips.push(Self::sign_flips(model, &mut signs));
            norm = n_new;
            reference = r_new;
            iterations += 1;
        }
    }

    /// Advances the control value by `increment` (λ, or τ for the indirect control) in one
    /// converged step, halving the increment on failure (at most
    /// [`QuasiStaticOptions::max_cuts`] times; the step then covers less than `increment`, see
    /// [`StepResult::increment`]). On each increment the tangents `[tangent, fallback...]` are
    /// tried in turn.
    ///
    /// Errors: a zero or non-finite increment; [`Error::NoConvergence`] with the residual history
    /// of the last attempt when all cuts are exhausted (the committed state is unchanged).
    pub fn advance<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        increment: f64,
    ) -> Result<StepResult> {
        self.check_model(model)?;
        if !(increment.is_finite() && increment != 0.0) {
            return Err(Error::param(
                "increment",
                increment,
                "must be finite and non-zero",
            ));
        }
        let t0 = Instant::now();
        self.evals = 0;
        self.assembly_time = 0.0;
        let lin0 = self.system.time;
        let fac0 = self.system.factorizations;
        let mut inc = increment;
        let mut cuts = 0;
        let mut failed = 0;
        let mut tangents = vec![self.opts.tangent];
        for t in &self.opts.fallback {
            if !tangents.contains(t) {
                tangents.push(*t);
            }
        }
        loop {
            let mut last = None;
            for &t in &tangents {
                match self.attempt(model, inc, t) {
                    Ok(c) => {
                        model.commit();
                        // Work of the converged node forces over the step (trapezoid).
                        let mut q6 = std::mem::take(&mut self.q6);
                        self.red.expand(&self.q, &mut q6);
                        let mut w = 0.0;
                        for (n, qn) in q6.iter().enumerate() {
                            for c in 0..6 {
                                let g = 6 * n + c;
                                w += 0.5 * (self.fint_committed[g] + self.fint[g]) * -qn[c];
                            }
                        }
                        self.red.expand(&self.qt, &mut q6);
                        for (n, qn) in q6.iter().enumerate() {
                            for c in 0..6 {
                                let g = 6 * n + c;
                                w += 0.5 * (self.fint_committed[g] + self.fint[g]) * qn[c];
                            }
                        }
                        self.q6 = q6;
                        self.external_work += w;
                        self.q.copy_from_slice(&self.qt);
                        self.r_committed.copy_from_slice(&self.r);
                        self.fint_committed.copy_from_slice(&self.fint);
                        self.step += 1;
                        let res = StepResult {
                            step: self.step,
                            lambda: self.lambda,
                            control: self.control_value(),
                            increment: inc,
                            iterations: c.iterations,
                            cuts,
                            failed_attempts: failed,
                            tangent: t,
                            residuals: c.residuals,
                            sign_changes: c.sign_changes,
                            energy_ratio: c.energy_ratio,
                            reactions: self.reactions(),
                            evaluations: self.evals,
                            factorizations: self.system.factorizations - fac0,
                            assembly_time: self.assembly_time,
                            linear_time: self.system.time - lin0,
                            wall_time: t0.elapsed().as_secs_f64(),
                            factor: self.system.current(),
                        };
                        let st = &mut self.stats;
                        st.steps += 1;
                        st.iterations += res.iterations;
                        st.cuts += cuts;
                        st.failed_attempts += failed;
                        st.evaluations += res.evaluations;
                        st.factorizations += res.factorizations;
                        st.assembly_time += res.assembly_time;
                        st.linear_time += res.linear_time;
                        return Ok(res);
                    }
                    Err((f, h)) => {
                        model.revert();
                        failed += 1;
                        last = Some((f, h, t));
                    }
                }
            }
            let (f, h, t) = last.expect("at least one tangent");
            if cuts >= self.opts.max_cuts {
                self.stats.failed_attempts += failed;
                self.stats.cuts += cuts;
                return Err(Error::NoConvergence {
                    step: self.step + 1,
                    message: format!(
                        "control increment {inc:e} (after {cuts} cuts of {increment:e}) from \
                         λ = {:e}, control {:e}; last attempt ({t:?} tangent): {f}",
                        self.lambda,
                        self.control_value()
                    ),
                    residuals: h,
                });
            }
            cuts += 1;
            inc *= 0.5;
        }
    }

    /// Runs steps until the control value reaches `end` (λ, or τ for the indirect control),
    /// starting with `increment` (its sign is taken from `end − current`): after an easy step
    /// the increment grows by [`QuasiStaticOptions::growth`] (up to
    /// [`QuasiStaticOptions::max_increment_factor`] × `increment`); after cuts it continues from
    /// the increment that converged. The last step lands exactly on `end`.
    pub fn run_to<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        end: f64,
        increment: f64,
    ) -> Result<Vec<StepResult>> {
        let mut out = Vec::new();
        self.drive(model, end, increment, &mut |_, _, s| {
            out.push(s.clone());
            true
        })?;
        Ok(out)
    }

    /// As [`QuasiStatic::run_to`], calling `on_step` after every converged step; the run stops
    /// early when it returns `false`. Returns the number of steps taken.
    pub fn run_to_with<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        end: f64,
        increment: f64,
        mut on_step: impl FnMut(&StepResult) -> bool,
    ) -> Result<usize> {
        self.drive(model, end, increment, &mut |_, _, s| on_step(s))
    }

    /// As [`QuasiStatic::run_to`], reporting to `observer` (the same [`Observer`] trait as the
    /// explicit solver): `on_start` with the committed state, `on_step` after every converged
    /// step (stopping when `should_stop` says so), `on_finish` with the last converged step's
    /// context (also when a step fails to converge: the error is returned after it).
    /// A quasi-static [`StepContext`] has `time` = λ (the pseudo-time, s), `dt` = the step's
    /// increment of λ, `v` zero, `mass_scaling` 1, `q`, `f_int`, `reactions` and the model's
    /// states of the converged step, and [`QuasiStatic::energy`]. Checkpoint hooks are not
    /// called (use [`QuasiStatic::checkpoint`]).
    pub fn run_observed<L: FacetLaw, O: Observer<L>>(
        &mut self,
        model: &mut Model<L>,
        end: f64,
        increment: f64,
        observer: &mut O,
    ) -> Result<QuasiStaticSummary> {
        let zeros = vec![Vec6::zeros(); self.n_nodes];
        let mut last_dt = 0.0;
        let context = |s: &Self, m: &Model<L>, dt: f64, f: &mut dyn FnMut(&StepContext<'_, L>)| {
            let q = s.displacements();
            let fi: Vec<Vec6> = s
                .fint_committed
                .chunks_exact(6)
                .map(Vec6::from_column_slice)
                .collect();
            let reactions = s.reactions();
            let energy = s.energy(m);
            let ctx = StepContext {
                step: s.step,
                time: s.lambda,
                dt,
                mass_scaling: 1.0,
                model: m,
                q: &q,
                v: &zeros,
                f_int: &fi,
                reactions: &reactions,
                energy: &energy,
            };
            f(&ctx);
        };
        context(self, model, 0.0, &mut |c| observer.on_start(c));
        let mut stopped = false;
        let result = self.drive(model, end, increment, &mut |s, m, res| {
            last_dt = res.increment;
            let mut stop = false;
            context(s, m, res.increment, &mut |c| {
                observer.on_step(c);
                stop = observer.should_stop(c);
            });
            stopped = stop;
            !stop
        });
        // Also after a load step that did not converge: the committed state is the last
        // converged step's.
        context(self, model, last_dt, &mut |c| observer.on_finish(c));
        let steps = result?;
        Ok(QuasiStaticSummary {
            steps,
            lambda: self.lambda,
            control: self.control_value(),
            stopped_by_observer: stopped,
            statistics: self.stats,
        })
    }

    fn drive<L: FacetLaw>(
        &mut self,
        model: &mut Model<L>,
        end: f64,
        increment: f64,
        on_step: &mut dyn FnMut(&Self, &Model<L>, &StepResult) -> bool,
    ) -> Result<usize> {
        if !end.is_finite() {
            return Err(Error::param("end", end, "must be finite"));
        }
        check_positive("increment", increment.abs())?;
        let start = self.control_value();
        let dir = (end - start).signum();
        let max_inc = increment.abs() * self.opts.max_increment_factor;
        let mut inc = increment.abs();
        let tol = 1e-12 * (end.abs().max(start.abs())).max(increment.abs());
        let mut n = 0;
        while dir * (end - self.control_value()) > tol {
            let remaining = (end - self.control_value()).abs();
            let take = inc.min(remaining);
            let res = self.advance(model, dir * take)?;
            n += 1;
            if res.cuts > 0 {
                inc = res.increment.abs();
            } else if res.iterations <= self.opts.easy_iterations && take == inc {
                inc = (inc * self.opts.growth).min(max_inc);
            }
            if !on_step(self, model, &res) {
                break;
            }
        }
        Ok(n)
    }
}

/// What [`QuasiStatic::run_observed`] returns.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct QuasiStaticSummary {
    /// Steps taken by this run.
    pub steps: usize,
    /// Load factor (pseudo-time) λ reached.
    pub lambda: f64,
    /// Control value reached (λ, or `c·Q` for the indirect control).
    pub control: f64,
    /// Whether an observer stopped the run.
    pub stopped_by_observer: bool,
    /// Totals over all steps of the solver so far.
    pub statistics: Statistics,
}
