//! Rigid ties during an explicit run: each tie is a reference body with the generalized mass
//! `Σ m t tᵀ (+ added)` of its tied components (formulation §4.1 rigid map; see
//! [`crate::mechanics::tie`]), integrated by the leapfrog on its free DOFs; the tied node
//! components ([`DofRole::Tied`]) are set from the body.

use super::{DofRole, Explicit, ExplicitOptions};
use crate::error::{Error, Result};
use crate::law::FacetLaw;
use crate::math::{Mat6, Vec6};
use crate::mechanics::{BoundaryConditions, Model, Prescribed, RefMotion};

/// How a tie's body DOF is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub(super) enum Drive {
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
pub(super) struct TieBody {
    /// Tied node components: DOF index `6·node + c` and row c of the node map `T_i`.
    pub(super) members: Vec<(usize, Vec6)>,
    /// Generalized mass `Σ m_c t tᵀ + M_added` (scaled), about the reference point.
    pub(super) mass: Mat6,
    /// Added mass (scaled).
    pub(super) added: Mat6,
    /// Damping matrix `Σ c m_c t tᵀ` of the tied components, 1/s × mass.
    pub(super) damp: Mat6,
    /// Inverse of `mass` with the non-free rows and columns replaced by the identity.
    pub(super) inv: Mat6,
    pub(super) drive: [Drive; 6],
    /// Spring to ground.
    pub(super) stiffness: Option<Mat6>,
    pub(super) q: Vec6,
    pub(super) v_half: Vec6,
    pub(super) v_new: Vec6,
    /// External generalized force on the body (loads + reaction + spring), previous/current.
    pub(super) g_prev: Vec6,
    pub(super) g_cur: Vec6,
    /// Damping force on the body, previous/current.
    pub(super) d_prev: Vec6,
    pub(super) d_cur: Vec6,
    pub(super) reaction: Vec6,
    pub(super) spring: Vec6,
}

/// Highest `ω²` (rad²/s²) of the rigid ties' springs on their bodies' masses
/// ([`crate::solver::timestep::tie_omega_sq`] over the free body DOFs); 0 without springs.
pub(super) fn tie_spring_omega_sq(ties: &[TieBody]) -> f64 {
    ties.iter()
        .filter_map(|b| {
            b.stiffness.as_ref().map(|k| {
                let free = b.drive.map(|d| d == Drive::Free);
                crate::solver::timestep::tie_omega_sq(&b.mass, k, &free)
            })
        })
        .fold(0.0f64, f64::max)
}

/// Builds the tie bodies: members and their node-map rows, generalized masses, damping, drives;
/// marks the tied DOFs [`DofRole::Tied`] in `roles`. Errors (naming the tie and DOF) on a body DOF that
/// is loaded or sprung but moves no mass, or on a singular free mass block.
pub(super) fn build_ties<L: FacetLaw>(
    model: &Model<L>,
    bcs: &BoundaryConditions,
    mass: &[f64],
    opts: &ExplicitOptions,
    roles: &mut [DofRole],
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
                roles[i] = DofRole::Tied;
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

impl Explicit {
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

    /// Sets the tie bodies from the initial node DOFs and velocities of
    /// [`Explicit::set_initial`], then the tied components from the bodies.
    pub(super) fn set_initial_ties(&mut self) -> Result<()> {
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

    /// Half-step start `V^{−½} = V^0 − ½Δt M⁻¹ G^0` on the free DOFs of the tie bodies (at
    /// time `t`, s), and the tied components from the bodies.
    pub(super) fn start_tie_bodies(&mut self, t: f64) {
        let dt = self.dt;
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

    /// Generalized force on tie body `b` at time `t` without damping and reaction:
    /// `Σ t_c (F_ext − F_int)_c` over the tied components, the body loads and the spring
    /// `−K B`. Also stores the spring force.
    pub(super) fn tie_force(&mut self, b: usize, t: f64) -> Vec6 {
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
    pub(super) fn tie_velocities(&mut self, b: usize, t: f64) {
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
}
