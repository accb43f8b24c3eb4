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

use super::energy::Energy;
use super::observer::{Observer, StepContext};
use super::timestep::stable_time_step;
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat6, Vec6};
use crate::mechanics::{BoundaryConditions, Model, Prescribed, RefMotion};

/// `constraint_of` marker of a node DOF that follows a rigid tie.
const TIED: usize = usize::MAX - 1;

/// How a tie's body DOF is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
enum Drive {
    /// From the forces (free or loaded).
    Free,
    /// Follows its prescribed motion (fixed or prescribed); a reaction is reported.
    Prescribed,
    /// Moves no tied component and has no mass: held still.
    Inert,
}

/// The reference body of a rigid tie during a run (formulation §4.1 rigid map; see
/// [`crate::mechanics::tie`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct TieBody {
    /// Tied node components: DOF index `6·node + c` and row c of the node map `T_i`.
    members: Vec<(usize, Vec6)>,
    /// Generalized mass `Σ m_c t tᵀ + M_added` (scaled), about the reference point.
    mass: Mat6,
    /// Added mass (scaled).
    added: Mat6,
    /// Damping matrix `Σ c m_c t tᵀ` of the tied components, 1/s × mass.
    damp: Mat6,
    /// Inverse of `mass` with the non-free rows and columns replaced by the identity.
    inv: Mat6,
    drive: [Drive; 6],
    /// Spring to ground.
    stiffness: Option<Mat6>,
    q: Vec6,
    v_half: Vec6,
    v_new: Vec6,
    /// External generalized force on the body (loads + reaction + spring), previous/current.
    g_prev: Vec6,
    g_cur: Vec6,
    /// Damping force on the body, previous/current.
    d_prev: Vec6,
    d_cur: Vec6,
    reaction: Vec6,
    spring: Vec6,
}

/// The normal supports of one node, with the inverse of their constraint mass matrix.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct SupportNode {
    node: usize,
    /// Support indices (1 to 3) and their unit normals.
    items: Vec<(usize, crate::math::Vec3)>,
    /// `1/m` of the free translations (0 on constrained ones).
    minv: [f64; 3],
    /// Inverse of `S = N M_f⁻¹ Nᵀ` (identity-padded to 3×3).
    sinv: crate::math::Mat3,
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

/// What the selective mass scaling did (see [`ExplicitOptions::target_time_step`]).
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
struct Selective {
    /// Mass factor per node (empty without selective scaling).
    factors: Vec<f64>,
    /// Added translational mass, t.
    added_mass: f64,
    /// Total translational mass before the selective scaling (nodes and tie bodies), t.
    total_mass: f64,
    scaled_nodes: usize,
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
        if opts.mass == MassKind::Block && !(bcs.ties.is_empty() && bcs.supports.is_empty()) {
            return Err(Error::param(
                "mass",
                "Block",
                "rigid ties and normal supports need MassKind::Lumped",
            ));
        }
        let ties = build_ties(model, &bcs, &mass, &opts, &mut constraint_of)?;
        let supports = build_supports(&bcs, &mass, &constraint_of)?;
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
        // Tied components: the mass-weighted rigid projection onto each body's free DOFs (the
        // body's momentum equals the tied components' momentum; prescribed body DOFs start at
        // rest), then the components from the body.
        for (b, body) in self.ties.iter_mut().enumerate() {
            let mut rq = Vec6::zeros();
            let mut rv = Vec6::zeros();
            for (i, row) in &body.members {
                let m = self.mass[*i];
                rq += row * (m * self.q[i / 6][i % 6]);
                rv += row * (m * self.v_half[i / 6][i % 6]);
            }
            let node_mass = body.mass - body.added;
            let skip: [bool; 6] =
                std::array::from_fn(|d| body.drive[d] != Drive::Free || node_mass[(d, d)] == 0.0);
            let restrict = |mut a: Mat6| {
                for d in (0..6).filter(|&d| skip[d]) {
                    for k in 0..6 {
                        a[(d, k)] = 0.0;
                        a[(k, d)] = 0.0;
                    }
                    a[(d, d)] = 1.0;
                }
                a
            };
            // The node part of the mass (the added mass takes the body's velocity); the whole
            // mass, positive definite on the free DOFs, where the nodes alone do not fix them.
            let a = restrict(node_mass);
            let ch = a
                .cholesky()
                .or_else(|| restrict(body.mass).cholesky())
                .ok_or_else(|| {
                    Error::Invalid(format!(
                        "set_initial: the mass of ties[{b}] is singular, cannot project"
                    ))
                })?;
            for d in (0..6).filter(|&d| skip[d]) {
                rq[d] = 0.0;
                rv[d] = 0.0;
            }
            body.q = ch.solve(&rq);
            body.v_half = ch.solve(&rv);
            for (i, row) in &body.members {
                self.q[i / 6][i % 6] = row.dot(&body.q);
                self.v_half[i / 6][i % 6] = row.dot(&body.v_half);
            }
        }
        Ok(())
    }

    /// Displacement `B = [U; Θ]` (mm, rad) of the body of tie `i` at the current step, or
    /// `None` for an unknown tie.
    pub fn tie_q(&self, i: usize) -> Option<Vec6> {
        self.ties.get(i).map(|b| b.q)
    }

    /// Velocity `V^{n−½}` (mm/s, rad/s) of the body of tie `i`.
    pub fn tie_velocity(&self, i: usize) -> Option<Vec6> {
        self.ties.get(i).map(|b| b.v_half)
    }

    /// Reaction `[F; M]` (N, N·mm, about the reference point) that the ground applies to the
    /// body of tie `i` at the last step: the reaction of its prescribed or fixed DOFs
    /// (including the body's inertia) plus its spring force `−K B` (so 0 on a free DOF without
    /// spring). Also in [`Explicit::reactions`] at [`BoundaryConditions::tie_reaction_offset`].
    pub fn tie_reaction(&self, i: usize) -> Option<Vec6> {
        self.ties.get(i).map(|b| b.reaction)
    }

    /// Force `−K B` (N, N·mm) of the spring of tie `i` on its body at the last step.
    pub fn tie_spring_force(&self, i: usize) -> Option<Vec6> {
        self.ties.get(i).map(|b| b.spring)
    }

    /// Generalized mass of the body of tie `i` about its reference point (tied components'
    /// scaled masses plus the added mass; t, t·mm, t·mm²).
    pub fn tie_mass(&self, i: usize) -> Option<Mat6> {
        self.ties.get(i).map(|b| b.mass)
    }

    /// Normal reaction (N, along the normal) of normal support `k` at the last step.
    pub fn support_reaction(&self, k: usize) -> Option<f64> {
        (k < self.bcs.supports.len()).then(|| self.reactions[self.bcs.support_reaction_offset(k)])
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

    fn prescribed_velocity(&self, c: usize, t: f64) -> f64 {
        let con = &self.bcs.constraints[c];
        let q = self.q[con.node as usize][con.dof.index()];
        match &con.motion {
            Prescribed::Velocity(h) => (h.integral(t + self.dt) - h.integral(t)) / self.dt,
            Prescribed::Displacement(h) => (h.value(t + self.dt) - q) / self.dt,
        }
    }

    /// Generalized force on tie body `b` at time `t` without damping and reaction:
    /// `Σ t_c (F_ext − F_int)_c` over the tied components, the body loads and the spring
    /// `−K B`. Also stores the spring force.
    fn tie_force(&mut self, b: usize, t: f64) -> Vec6 {
        let body = &self.ties[b];
        let mut g = Vec6::zeros();
        for (i, row) in &body.members {
            g += row * (self.g_cur[*i] - self.f_int[i / 6][i % 6]);
        }
        let spring = body
            .stiffness
            .as_ref()
            .map_or_else(Vec6::zeros, |k| -(k * body.q));
        g += spring;
        for (d, m) in self.bcs.ties[b].motion.iter().enumerate() {
            if let RefMotion::Force(h) = m {
                g[d] += h.value(t);
            }
        }
        self.ties[b].spring = spring;
        g
    }

    /// Velocity `V^{n+½}` of tie body `b` (leapfrog on its free DOFs with the coupling to the
    /// prescribed ones, `M_ff ΔV_f = Δt (G − C V^{n−½})_f − M_fp ΔV_p`), its reaction
    /// `R_p = (M ΔV)_p/Δt − G_p`, and the velocities of its tied node components `t·V`.
    fn tie_velocities(&mut self, b: usize, t: f64) {
        let dt = self.dt;
        let g = self.tie_force(b, t);
        let mut vp = Vec6::zeros();
        for d in 0..6 {
            vp[d] = match (&self.bcs.ties[b].motion[d], self.ties[b].drive[d]) {
                (_, Drive::Free) => 0.0,
                (_, Drive::Inert) | (RefMotion::Fixed, _) => -self.ties[b].q[d] / dt,
                (RefMotion::Prescribed(Prescribed::Velocity(h)), _) => {
                    (h.integral(t + dt) - h.integral(t)) / dt
                }
                (RefMotion::Prescribed(Prescribed::Displacement(h)), _) => {
                    (h.value(t + dt) - self.ties[b].q[d]) / dt
                }
                (RefMotion::Free | RefMotion::Force(_), _) => 0.0,
            };
        }
        let body = &mut self.ties[b];
        let vm = body.v_half;
        let mut damp = body.damp * vm;
        let mut dv_c = Vec6::zeros();
        for d in 0..6 {
            if body.drive[d] == Drive::Free {
                continue;
            }
            damp[d] = 0.0;
            dv_c[d] = vp[d] - vm[d];
        }
        let coupling = body.mass * dv_c;
        let rhs = Vec6::from_fn(|d, _| {
            if body.drive[d] == Drive::Free {
                dt * (g[d] - damp[d]) - coupling[d]
            } else {
                0.0
            }
        });
        let x = body.inv * rhs;
        let mut dv = dv_c;
        for d in (0..6).filter(|&d| body.drive[d] == Drive::Free) {
            dv[d] = x[d];
        }
        let mdv = body.mass * dv;
        let mut reaction = Vec6::zeros();
        for d in (0..6).filter(|&d| body.drive[d] == Drive::Prescribed) {
            reaction[d] = mdv[d] / dt - g[d];
        }
        body.v_new = vm + dv;
        // Reported: everything the ground applies to the body (supports and spring).
        let reaction = reaction + body.spring;
        body.reaction = reaction;
        body.d_cur = damp;
        // External force on the body: what is not transmitted by the tied components.
        let mut ext = reaction;
        for (d, m) in self.bcs.ties[b].motion.iter().enumerate() {
            if let RefMotion::Force(h) = m {
                ext[d] += h.value(t);
            }
        }
        body.g_cur = ext;
        for (i, row) in &body.members {
            self.v_new[i / 6][i % 6] = row.dot(&body.v_new);
        }
        let off = self.bcs.tie_reaction_offset(b);
        self.reactions[off..off + 6].copy_from_slice(reaction.as_slice());
    }

    /// Projects the velocities of the supported nodes so that `n·Q^{n+1} = 0` for every normal
    /// support, with the mass metric on the free translations; the normal reactions
    /// `λ = −y/Δt` (N) are added to the node forces.
    fn support_velocities(&mut self) {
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
    /// [`Error::Diverged`], and so does the blow-up guard
    /// ([`ExplicitOptions::blowup_guard`]: a node moved farther than the model's size, or a
    /// kinetic energy far below zero), naming the step, the time, the node and the quantity.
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
            // ... and on the free DOFs of the tie bodies.
            for b in 0..self.ties.len() {
                let g = self.tie_force(b, t);
                let body = &mut self.ties[b];
                let rhs = Vec6::from_fn(|d, _| {
                    if body.drive[d] == Drive::Free {
                        g[d]
                    } else {
                        0.0
                    }
                });
                let acc = body.inv * rhs;
                for d in (0..6).filter(|&d| body.drive[d] == Drive::Free) {
                    body.v_half[d] -= 0.5 * dt * acc[d];
                }
                for (i, row) in &body.members {
                    self.v_half[i / 6][i % 6] = row.dot(&body.v_half);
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
                } else if c == TIED {
                    // Set from the tie body below.
                    self.d_cur[i] = 0.0;
                    continue;
                } else {
                    self.d_cur[i] = 0.0;
                    vp = self.prescribed_velocity(c, t);
                    let r = m * (vp - vm) / dt + self.f_int[a][b] - self.g_cur[i];
                    self.reactions[c] = r;
                    self.g_cur[i] += r;
                }
                self.v_new[a][b] = vp;
            }
            for b in 0..self.ties.len() {
                self.tie_velocities(b, t);
            }
            self.support_velocities();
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
        let lim = self.guard_length;
        let mut far = None;
        for (nd, (qa, va)) in self.q.iter_mut().zip(&self.v_new).enumerate() {
            *qa += va * dt;
            if far.is_none() && (qa[0].abs() > lim || qa[1].abs() > lim || qa[2].abs() > lim) {
                far = Some(nd);
            }
        }
        if let Some(nd) = far {
            let u = self.q[nd];
            return Err(Error::Diverged {
                step: n,
                time: t,
                facet: usize::MAX,
                message: format!(
                    "node {nd} moved by ({:.3e}, {:.3e}, {:.3e}) mm, more than the specimen's \
                     size {lim:.4} mm (bounding-box diagonal): the run is unstable (time step \
                     {dt:.4e} s, stable estimate {:.4e} s)",
                    u[0], u[1], u[2], self.stable_dt
                ),
            });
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

    /// Blow-up guard on the kinetic energy `K = ½ V^{n−½}·M V^{n+½}` of step `n` (time `t`,
    /// s). The leapfrog conserves `K + U` exactly (U the elastic energy) and, below the
    /// critical step, `K + U ≥ 0` with `K ≥ −(θ²/4)/(1 − θ²/4) · (W_ext + E_kin,0)` for a mode
    /// at `θ = ωΔt` (≥ −2.6 × the energy put in at θ = 1.7, the automatic step with a tight
    /// estimate). A growing (unstable) mode has `K = −U` with U growing without bound, while
    /// the energy put in stays bounded. The run stops when `−K > 10 · max(|W_ext|, E_kin,0) >
    /// 0`, naming the node whose share of K is the most negative.
    fn check_kinetic(&self, n: usize, t: f64) -> Result<()> {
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
            facet: usize::MAX,
            message: format!(
                "kinetic energy ½V^(n-½)·M·V^(n+½) = {k:.4e} N·mm, below −10 × the energy put \
                 in ({scale:.4e} N·mm; internal work {:.4e} N·mm; most negative at node {}, \
                 {:.3e} N·mm): a growing mode, the time step {:.4e} s is above the stable limit \
                 (stable estimate {:.4e} s)",
                e.internal_work, worst.0, worst.1, self.dt, self.stable_dt
            ),
        })
    }

    /// Runs `n_steps` steps (or until the observer asks to stop), calling `on_start` and
    /// `on_finish`.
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
                let ck: ExplicitCheckpoint<L::State> = serde_json::from_str(&json)
                    .map_err(|e| Error::Invalid(format!("resume: unreadable checkpoint: {e}")))?;
                *self = Explicit::restore(model, ck)?;
                n_steps = n_steps.saturating_sub(self.step);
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
                let ck = self.checkpoint(model)?;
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
fn check_fixed_step<L: FacetLaw>(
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
            let w = super::timestep::power_omega_max(model, 1000, 1e-7)?;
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

/// Highest `ω²` (rad²/s²) of the rigid ties' springs on their bodies' masses
/// ([`super::timestep::tie_omega_sq`] over the free body DOFs); 0 without springs.
fn tie_spring_omega_sq(ties: &[TieBody]) -> f64 {
    ties.iter()
        .filter_map(|b| {
            b.stiffness.as_ref().map(|k| {
                let free = b.drive.map(|d| d == Drive::Free);
                super::timestep::tie_omega_sq(&b.mass, k, &free)
            })
        })
        .fold(0.0f64, f64::max)
}

/// Selective mass scaling to `target` (s): the admissible lattice bound is
/// `ω_L² = (2·safety/target)² − ω_spring²` with the tie springs' `ω_spring²` on the bodies
/// before the scaling (raising tied node masses only lowers it, so the final bound
/// `ω_L² + ω_spring²` stays below `(2·safety/target)²`); each node's masses are multiplied by
/// the factor of [`super::timestep::selective_mass_factors`].
fn selective_scaling<L: FacetLaw>(
    model: &mut Model<L>,
    bcs: &BoundaryConditions,
    opts: &ExplicitOptions,
    target: f64,
) -> Result<Selective> {
    let nn = model.n_nodes();
    let mass: Vec<f64> = model
        .masses()
        .lumped
        .iter()
        .flat_map(|m| m.iter().copied().collect::<Vec<_>>())
        .collect();
    let mut constraint_of = vec![usize::MAX; 6 * nn];
    for (i, c) in bcs.constraints.iter().enumerate() {
        constraint_of[6 * c.node as usize + c.dof.index()] = i;
    }
    let ties = build_ties(model, bcs, &mass, opts, &mut constraint_of)?;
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
    let rows = super::timestep::gershgorin_rows(model);
    let factors = super::timestep::selective_mass_factors(&rows, &mass, w_lattice2)?;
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

/// Builds the tie bodies: members and their node-map rows, generalized masses, damping, drives;
/// marks the tied DOFs in `constraint_of`. Errors (naming the tie and DOF) on a body DOF that
/// is loaded or sprung but moves no mass, or on a singular free mass block.
fn build_ties<L: FacetLaw>(
    model: &Model<L>,
    bcs: &BoundaryConditions,
    mass: &[f64],
    opts: &ExplicitOptions,
    constraint_of: &mut [usize],
) -> Result<Vec<TieBody>> {
    let x = model.positions();
    let mut out = Vec::with_capacity(bcs.ties.len());
    for (ti, tie) in bcs.ties.iter().enumerate() {
        let mut members = Vec::new();
        let mut m_b = Mat6::zeros();
        let mut c_b = Mat6::zeros();
        for &n in &tie.nodes {
            let t = tie.transform(&x[n as usize]);
            for c in (0..6).filter(|&c| tie.tied[c]) {
                let i = 6 * n as usize + c;
                constraint_of[i] = TIED;
                let row: Vec6 = t.row(c).transpose();
                let tt = row * row.transpose();
                m_b += tt * mass[i];
                let cd = if c < 3 {
                    opts.damping_translation
                } else {
                    opts.damping_rotation
                };
                c_b += tt * (cd * mass[i]);
                members.push((i, row));
            }
        }
        let added = tie.mass.unwrap_or_else(Mat6::zeros) * opts.mass_scaling;
        m_b += added;
        let mut drive = [Drive::Free; 6];
        for d in 0..6 {
            let name = format!("ties[{ti}].motion[{:?}]", crate::mechanics::Dof::ALL[d]);
            let inert = m_b[(d, d)] == 0.0;
            let sprung = tie
                .stiffness
                .as_ref()
                .is_some_and(|k| k.row(d).iter().any(|v| *v != 0.0));
            drive[d] = match (&tie.motion[d], inert) {
                (RefMotion::Fixed | RefMotion::Prescribed(_), _) => Drive::Prescribed,
                (RefMotion::Force(_), true) => {
                    return Err(Error::param(
                        &name,
                        "Force",
                        "this body DOF moves no tied component and has no added mass",
                    ))
                }
                (RefMotion::Free, true) if sprung => {
                    return Err(Error::param(
                        &name,
                        "Free",
                        "a sprung body DOF that moves no tied component needs an added mass \
                         or Fixed",
                    ))
                }
                (RefMotion::Free, true) => Drive::Inert,
                _ => Drive::Free,
            };
        }
        let mut a = m_b;
        for d in (0..6).filter(|&d| drive[d] != Drive::Free) {
            for k in 0..6 {
                a[(d, k)] = 0.0;
                a[(k, d)] = 0.0;
            }
            a[(d, d)] = 1.0;
        }
        let inv = a.cholesky().map(|ch| ch.inverse()).ok_or_else(|| {
            Error::param(
                &format!("ties[{ti}]"),
                format!("{:?}", drive),
                "the mass of the free body DOFs is singular (e.g. tied nodes on one line); \
                     fix the undetermined rotation or add a mass",
            )
        })?;
        out.push(TieBody {
            members,
            mass: m_b,
            added,
            damp: c_b,
            inv,
            drive,
            stiffness: tie.stiffness,
            q: Vec6::zeros(),
            v_half: Vec6::zeros(),
            v_new: Vec6::zeros(),
            g_prev: Vec6::zeros(),
            g_cur: Vec6::zeros(),
            d_prev: Vec6::zeros(),
            d_cur: Vec6::zeros(),
            reaction: Vec6::zeros(),
            spring: Vec6::zeros(),
        });
    }
    Ok(out)
}

/// Groups the normal supports per node and inverts their constraint mass matrices.
fn build_supports(
    bcs: &BoundaryConditions,
    mass: &[f64],
    constraint_of: &[usize],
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
                    if constraint_of[6 * nd + c] == usize::MAX {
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
    /// (its masses either unscaled, then the checkpoint's uniform and selective mass scaling
    /// are applied, or already scaled). Errors if the sizes or masses do not match.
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
        let fac = &solver.selective.factors;
        let node_f = |i: usize| if fac.is_empty() { 1.0 } else { fac[i / 6] };
        let same = |f: f64, sel: bool| {
            m.iter().zip(&solver.mass).enumerate().all(|(i, (a, b))| {
                let g = if sel { f * node_f(i) } else { f };
                (a * g - b).abs() <= 1e-12 * b.abs()
            })
        };
        if !fac.is_empty() && fac.len() != model.n_nodes() {
            return Err(Error::Invalid(
                "restore: the checkpoint's node mass factors do not match the model".into(),
            ));
        }
        if (s != 1.0 || !fac.is_empty()) && same(s, true) {
            if s != 1.0 {
                model.scale_masses(s)?;
            }
            if !fac.is_empty() {
                model.scale_node_masses(fac)?;
            }
        } else if !same(1.0, false) {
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
    checkpoint: bool,
}

impl<L: FacetLaw, O: Observer<L>> Observer<L> for StopProbe<'_, O> {
    fn on_step(&mut self, ctx: &StepContext<'_, L>) {
        self.inner.on_step(ctx);
        self.stop = self.inner.should_stop(ctx);
        self.checkpoint = self.inner.wants_checkpoint(ctx);
    }
}

thread_local! {
    static RESUME: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with the checkpoint `json` (of an [`ExplicitCheckpoint`], as handed to
/// [`Observer::on_checkpoint`]) pending on this thread: the first [`Explicit::run`] of `f` that
/// starts at step 0 restores its solver and model from it instead of starting, calls
/// `on_resume` instead of `on_start`, and runs only the steps the interrupted run had left.
/// The continuation is bit-identical to the uninterrupted run.
pub fn resume_from<T>(json: String, f: impl FnOnce() -> T) -> T {
    RESUME.with(|r| *r.borrow_mut() = Some(json));
    let out = f();
    RESUME.with(|r| *r.borrow_mut() = None);
    out
}
